#pragma once
//! XXH3-128 content hashes for cache keys and file inputs (docs/architecture.md, "The runtime").
#include <cstdint>
#include <string>
#include <string_view>

namespace patina {

struct Hash128 {
  std::uint64_t lo = 0, hi = 0;
  std::string hex() const;  //!< 32 lowercase hex digits, hi first
  static Hash128 from_hex(std::string_view hex);  //!< \throw Error on malformed input
  bool operator==(const Hash128&) const = default;
  auto operator<=>(const Hash128&) const = default;
};

//! Streaming XXH3-128. Feed typed fields through the helpers so that two different
//! field sequences cannot collide by concatenation (strings are length-prefixed).
class Hasher {
 public:
  Hasher();
  ~Hasher();
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;
  Hasher& bytes(const void* data, std::size_t n);
  Hasher& str(std::string_view s);
  Hasher& u64(std::uint64_t v);
  Hasher& i64(std::int64_t v);
  Hasher& f64(double v);  //!< hashes the bit pattern; -0.0 is folded into 0.0
  Hasher& hash(const Hash128& h);
  Hash128 digest() const;

 private:
  void* state_;
};

Hash128 hash_bytes(const void* data, std::size_t n);
Hash128 hash_file(const std::string& path);  //!< \throw IoError if unreadable
std::uint64_t checksum64(const void* data, std::size_t n);  //!< XXH3-64, for cache entries

}  // namespace patina
