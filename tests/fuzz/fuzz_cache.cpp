// Fuzz harness: the cache entry decoder (framework/cache.cpp Cache::load, and through it the
// value readers every value type registers). The input is an entry's contents after its
// header (output count, then per output: port, type, version, payload); the harness adds a
// valid header and checksum, so that inputs reach the decoding rather than the checksum test.
// A damaged entry must come back as "not cached" with a warning, never as a crash.
#include <memory>

#include "framework/binary.h"
#include "framework/cache.h"
#include "framework/errors.h"
#include "framework/hash.h"
#include "framework/registry.h"
#include "tests/fuzz/fuzz_target.h"

PATINA_FUZZ_TARGET(cache) {
  const patina::Registry& registry = patina::fuzz::registry();
  const patina::Hash128 key{0x0123456789abcdefull, 0xfedcba9876543210ull};
  patina::BinaryWriter w;
  const char magic[8] = {'P', 'A', 'T', 'I', 'N', 'A', 'C', '1'};
  w.pod(magic);
  w.u32(1);
  w.u64(key.lo);
  w.u64(key.hi);
  w.str("fuzz");
  w.str("fuzz");
  std::string bytes = w.take();
  bytes.append(reinterpret_cast<const char*>(data), size);
  const std::uint64_t sum = patina::checksum64(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&sum), 8);
  const auto dir = patina::fuzz::scratch_dir() / "cache";
  patina::Cache cache(dir);
  const auto entry = cache.entry_path(key);
  std::filesystem::create_directories(entry.parent_path());
  patina::fuzz::write_scratch(std::filesystem::relative(entry, patina::fuzz::scratch_dir()).string(), bytes);
  std::string warning;
  try {
    (void)cache.load(key, registry, &warning);
  } catch (const patina::Error&) {
  }
}
