#include "framework/cache.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>

#include "framework/binary.h"
#include "framework/errors.h"
#include "framework/registry.h"

namespace patina {

namespace fs = std::filesystem;

namespace {
constexpr char kMagic[8] = {'P', 'A', 'T', 'I', 'N', 'A', 'C', '1'};
constexpr std::uint32_t kFormat = 1;

// A read-only view of a whole file (mmap: hashing and decoding read the page cache in place;
// reading entries into strings made a warm run mostly memmove and page faults).
class MappedFile {
 public:
  explicit MappedFile(const fs::path& p) {
    int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && st.st_size > 0) {
      void* m = ::mmap(nullptr, std::size_t(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
      if (m != MAP_FAILED) {
        data_ = static_cast<const char*>(m);
        size_ = std::size_t(st.st_size);
      }
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const { return data_ ? std::string_view(data_, size_) : std::string_view(); }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

struct Header {
  Hash128 key;
  std::string node_type, node_id;
};

// Verifies magic and checksum; returns a reader positioned after the header.
// Throws IoError describing the damage.
Header check(std::string_view bytes, BinaryReader& r) {
  if (bytes.size() < sizeof kMagic + 4 + 16 + 8) throw IoError("truncated (" + std::to_string(bytes.size()) + " bytes)");
  if (!std::equal(kMagic, kMagic + 8, bytes.data())) throw IoError("not a Patina cache entry (bad magic)");
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (checksum64(bytes.data(), bytes.size() - 8) != stored) throw IoError("checksum mismatch (truncated or overwritten)");
  r.pod<std::array<char, 8>>();
  if (r.u32() != kFormat) throw IoError("unknown entry format");
  Header h;
  h.key.lo = r.u64();
  h.key.hi = r.u64();
  h.node_type = r.str();
  h.node_id = r.str();
  return h;
}
}  // namespace

Cache::Cache(fs::path dir) : dir_(std::move(dir)) {}

fs::path Cache::entry_path(const Hash128& key) const {
  std::string hex = key.hex();
  return dir_ / hex.substr(0, 2) / (hex + ".entry");
}

bool Cache::contains(const Hash128& key) const { return enabled() && fs::is_regular_file(entry_path(key)); }

std::optional<NodeOutputs> Cache::load(const Hash128& key, const Registry& registry, std::string* warning,
                                       const std::vector<std::string>* only_types) const {
  if (!enabled()) return std::nullopt;
  fs::path p = entry_path(key);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  MappedFile file(p);
  std::string_view bytes = file.view();
  auto discard = [&](const std::string& why) -> std::optional<NodeOutputs> {
    if (warning) *warning = "cache entry " + p.string() + " is damaged (" + why + "); discarded, recomputing";
    fs::remove(p, ec);
    return std::nullopt;
  };
  try {
    BinaryReader r(bytes);
    Header h = check(bytes, r);
    if (h.key != key) return discard("stored under another key");
    NodeOutputs out;
    std::uint32_t n = r.u32();
    for (std::uint32_t i = 0; i < n; ++i) {
      std::string port = r.str(), type = r.str();
      std::uint32_t version = r.u32();
      std::string_view payload = r.view();
      const ValueType* vt = registry.type(type);
      if (!vt || !vt->read) return discard("unknown value type '" + type + "'");
      if (vt->version != version) {
        // Written by another version of Patina: not damage, just stale.
        fs::remove(p, ec);
        return std::nullopt;
      }
      if (only_types && std::find(only_types->begin(), only_types->end(), type) == only_types->end()) continue;
      BinaryReader pr(payload);
      out[port] = vt->read(pr);
      if (!pr.at_end()) return discard("value '" + port + "' has trailing bytes");
    }
    fs::last_write_time(p, fs::file_time_type::clock::now(), ec);  // LRU for gc
    return out;
  } catch (const std::exception& e) {
    return discard(e.what());
  }
}

bool Cache::verify(const Hash128& key, std::string* warning) const {
  if (!enabled()) return false;
  fs::path p = entry_path(key);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return false;
  MappedFile file(p);
  std::string_view bytes = file.view();
  try {
    BinaryReader r(bytes);
    Header h = check(bytes, r);
    if (h.key != key) throw IoError("stored under another key");
  } catch (const std::exception& e) {
    if (warning) *warning = "cache entry " + p.string() + " is damaged (" + e.what() + "); discarded, recomputing";
    fs::remove(p, ec);
    return false;
  }
  fs::last_write_time(p, fs::file_time_type::clock::now(), ec);
  return true;
}

void Cache::store(const Hash128& key, const std::string& node_type, const std::string& node_id,
                  const NodeOutputs& outputs, const Registry& registry) const {
  if (!enabled()) return;
  BinaryWriter w;
  w.pod(kMagic);
  w.u32(kFormat);
  w.u64(key.lo);
  w.u64(key.hi);
  w.str(node_type);
  w.str(node_id);
  w.u32(static_cast<std::uint32_t>(outputs.size()));
  for (const auto& [port, value] : outputs) {
    if (!value) throw IoError("node '" + node_id + "' left output '" + port + "' empty");
    std::string type(value->type_name());
    const ValueType* vt = registry.type(type);
    if (!vt || !vt->write) throw IoError("value type '" + type + "' cannot be cached (no serializer registered)");
    BinaryWriter pw;
    vt->write(*value, pw);
    w.str(port);
    w.str(type);
    w.u32(vt->version);
    w.str(pw.data());
  }
  std::string bytes = w.take();
  std::uint64_t sum = checksum64(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&sum), 8);

  fs::path p = entry_path(key);
  fs::create_directories(p.parent_path());
  static std::atomic<unsigned> counter{0};
  fs::path tmp = p;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw IoError(tmp.string() + ": cannot write cache entry (disk full or no permission?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);  // atomic on POSIX; a concurrent writer of the same key wrote the same bytes
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(p.string() + ": cannot move cache entry into place: " + ec.message());
  }
}

std::vector<CacheEntryInfo> Cache::list() const {
  std::vector<CacheEntryInfo> out;
  std::error_code ec;
  if (!enabled() || !fs::is_directory(dir_, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir_, ec)) {
    if (!e.is_regular_file() || e.path().extension() != ".entry") continue;
    CacheEntryInfo info;
    info.file = e.path();
    info.bytes = e.file_size();
    info.last_used = e.last_write_time();
    MappedFile file(e.path());
    std::string_view bytes = file.view();
    try {
      BinaryReader r(bytes);
      Header h = check(bytes, r);
      info.key = h.key;
      info.node_type = h.node_type;
      info.node_id = h.node_id;
    } catch (const std::exception& ex) {
      info.node_type = std::string("(damaged: ") + ex.what() + ")";
    }
    out.push_back(std::move(info));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.file < b.file; });
  return out;
}

std::uint64_t Cache::size_bytes() const {
  std::uint64_t total = 0;
  std::error_code ec;
  if (!enabled() || !fs::is_directory(dir_, ec)) return 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_, ec))
    if (e.is_regular_file()) total += e.file_size();
  return total;
}

void Cache::clear() const {
  std::error_code ec;
  if (!enabled() || !fs::is_directory(dir_, ec)) return;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    // only what the cache itself writes: two-hex-digit shard folders
    auto name = e.path().filename().string();
    if (e.is_directory() && name.size() == 2) fs::remove_all(e.path(), ec);
  }
}

std::size_t Cache::gc(std::uint64_t max_bytes) const {
  std::size_t removed = 0;
  std::error_code ec;
  if (!enabled() || !fs::is_directory(dir_, ec)) return 0;
  auto now = fs::file_time_type::clock::now();
  for (const auto& e : fs::recursive_directory_iterator(dir_, ec)) {
    if (!e.is_regular_file()) continue;
    if (e.path().string().find(".tmp.") != std::string::npos && now - e.last_write_time() > std::chrono::minutes(10)) {
      if (fs::remove(e.path(), ec)) ++removed;
    }
  }
  auto entries = list();
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.last_used < b.last_used; });
  std::uint64_t total = 0;
  for (const auto& e : entries) total += e.bytes;
  for (const auto& e : entries) {
    if (total <= max_bytes) break;
    if (fs::remove(e.file, ec)) {
      total -= e.bytes;
      ++removed;
    }
  }
  return removed;
}

}  // namespace patina
