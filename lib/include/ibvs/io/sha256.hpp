#pragma once
// SHA-256 (FIPS 180-4), incremental: the digest a manifest records of the rows
// a run wrote, so that merge and resume notice any edit of them. A
// cryptographic digest rather than a fast 64-bit one (FNV, xxhash): an edit
// made to keep an FNV sum unchanged takes seconds to find, and the cost
// (about 5 ns per byte, a 100-byte row per trial of milliseconds) is nothing.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace ibvs::io {

class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  /// The digest as 64 lowercase hex digits; the object is spent afterwards.
  std::string hex();

 private:
  void block(const unsigned char* p);
  std::array<std::uint32_t, 8> h_;
  std::array<unsigned char, 64> buf_{};
  std::size_t used_ = 0;
  std::uint64_t bytes_ = 0;
};

/// SHA-256 of a whole string, as hex.
std::string sha256_hex(std::string_view bytes);

}  // namespace ibvs::io
