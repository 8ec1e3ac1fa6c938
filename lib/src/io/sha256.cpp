#include "ibvs/io/sha256.hpp"

namespace ibvs::io {

Sha256::Sha256() { sha256_init(&ctx_); }

void Sha256::update(std::string_view bytes) {
  sha256_update(&ctx_, bytes.size(), reinterpret_cast<const std::uint8_t*>(bytes.data()));
}

std::string Sha256::hex() const {
  sha256_ctx copy = ctx_;  // nettle's digest resets the context it finishes
  std::array<std::uint8_t, SHA256_DIGEST_SIZE> d{};
  sha256_digest(&copy, d.size(), d.data());
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s(2 * d.size(), '0');
  for (std::size_t i = 0; i < d.size(); ++i) {
    s[2 * i] = kHex[d[i] >> 4];
    s[2 * i + 1] = kHex[d[i] & 15];
  }
  return s;
}

std::string sha256_hex(std::string_view bytes) {
  Sha256 h;
  h.update(bytes);
  return h.hex();
}

}  // namespace ibvs::io
