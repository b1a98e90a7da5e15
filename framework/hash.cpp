#include "framework/hash.h"

#include <cstdio>
#include <fstream>
#include <vector>

#include <xxhash.h>

#include "framework/errors.h"

namespace patina {

std::string Hash128::hex() const {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(hi),
                static_cast<unsigned long long>(lo));
  return buf;
}

Hash128 Hash128::from_hex(std::string_view hex) {
  if (hex.size() != 32) throw Error("malformed hash '" + std::string(hex) + "' (need 32 hex digits)");
  auto part = [&](std::string_view s) {
    std::uint64_t v = 0;
    for (char c : s) {
      int d;
      if (c >= '0' && c <= '9') d = c - '0';
      else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
      else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
      else throw Error("malformed hash '" + std::string(hex) + "'");
      v = (v << 4) | std::uint64_t(d);
    }
    return v;
  };
  return Hash128{part(hex.substr(16)), part(hex.substr(0, 16))};
}

Hasher::Hasher() : state_(XXH3_createState()) { XXH3_128bits_reset(static_cast<XXH3_state_t*>(state_)); }
Hasher::~Hasher() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

Hasher& Hasher::bytes(const void* data, std::size_t n) {
  XXH3_128bits_update(static_cast<XXH3_state_t*>(state_), data, n);
  return *this;
}
Hasher& Hasher::str(std::string_view s) {
  u64(s.size());
  return bytes(s.data(), s.size());
}
Hasher& Hasher::u64(std::uint64_t v) { return bytes(&v, sizeof v); }
Hasher& Hasher::i64(std::int64_t v) { return bytes(&v, sizeof v); }
Hasher& Hasher::f64(double v) {
  if (v == 0.0) v = 0.0;  // fold -0.0
  return bytes(&v, sizeof v);
}
Hasher& Hasher::hash(const Hash128& h) {
  u64(h.lo);
  return u64(h.hi);
}
Hash128 Hasher::digest() const {
  XXH128_hash_t d = XXH3_128bits_digest(static_cast<XXH3_state_t*>(state_));
  return Hash128{d.low64, d.high64};
}

Hash128 hash_bytes(const void* data, std::size_t n) {
  XXH128_hash_t d = XXH3_128bits(data, n);
  return Hash128{d.low64, d.high64};
}

Hash128 hash_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading");
  Hasher h;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    if (in.gcount() > 0) h.bytes(buf.data(), std::size_t(in.gcount()));
  }
  if (in.bad()) throw IoError(path + ": read error");
  return h.digest();
}

std::uint64_t checksum64(const void* data, std::size_t n) { return XXH3_64bits(data, n); }

}  // namespace patina
