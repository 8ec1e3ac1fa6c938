#pragma once
// SHA-256 (FIPS 180-4), incremental, from Debian's nettle: the digest a
// manifest records of the rows a run wrote and the journal's row hashes, so
// that merge and resume notice any edit of them. A cryptographic digest
// rather than a fast 64-bit one (FNV, xxhash): an edit made to keep an FNV sum
// unchanged takes seconds to find. nettle uses the CPU's SHA instructions
// where there are any; a 300-byte row costs well under a microsecond.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include <nettle/sha2.h>

namespace ibvs::io {

class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  /// The digest of what was fed so far, as 64 lowercase hex digits; the
  /// object is left unchanged (more bytes may follow).
  std::string hex() const;

 private:
  sha256_ctx ctx_;
};

/// SHA-256 of a whole string, as hex.
std::string sha256_hex(std::string_view bytes);

}  // namespace ibvs::io
