#include "framework/cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

#include "framework/binary.h"
#include "framework/errors.h"
#include "framework/registry.h"

namespace patina {

std::filesystem::path default_cache_dir(const std::filesystem::path& graph_file) {
  return std::filesystem::absolute(graph_file).parent_path() / ".patina-cache";
}

namespace fs = std::filesystem;

namespace {
constexpr char kMagic[8] = {'P', 'A', 'T', 'I', 'N', 'A', 'C', '1'};
constexpr std::uint32_t kFormat = 1;

// A read-only view of a whole file (mmap: hashing and decoding read the page cache in place;
// reading entries into strings made a warm run mostly memmove and page faults). Entries are
// never modified in place (only replaced by rename or removed), so a mapping stays valid
// even when another process removes the file. `error()` is the errno of a failed open or map:
// ENOENT is a miss, anything else (EMFILE, ENOMEM under `ulimit -v`) is no reason to discard
// the entry.
class MappedFile {
 public:
  explicit MappedFile(const fs::path& p) {
    int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      error_ = errno;
      return;
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      error_ = errno;
    } else if (st.st_size > 0) {
      void* m = ::mmap(nullptr, std::size_t(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
      if (m == MAP_FAILED) error_ = errno;
      else {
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
  int error() const { return error_; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  int error_ = 0;
};

std::string sys_error(int err) { return std::strerror(err); }

// Writes all of [p, p + n) to fd; false with errno set on failure.
bool write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= std::size_t(w);
  }
  return true;
}

bool is_temporary(const fs::path& p) { return p.filename().string().find(".tmp.") != std::string::npos; }

// Directory walks that tolerate entries vanishing under them (another process's gc, clear or
// rename): a file that is gone by the time it is looked at is simply not listed.
template <class F>
void walk_files(const fs::path& dir, F&& f) {
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  while (!ec && it != end) {
    const fs::directory_entry& e = *it;
    std::error_code fe;
    if (e.is_regular_file(fe)) f(e.path());
    it.increment(ec);
    if (ec) {  // the folder being walked vanished: go on with what is left
      ec.clear();
      break;
    }
  }
}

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

bool Cache::contains(const Hash128& key) const {
  std::error_code ec;
  return enabled() && fs::is_regular_file(entry_path(key), ec);
}

bool Cache::touch(const Hash128& key) const {
  if (!enabled()) return false;
  // utimensat(UTIME_NOW): one call, and a read-only cache just reports failure
  return ::utimensat(AT_FDCWD, entry_path(key).c_str(), nullptr, 0) == 0 || errno != ENOENT;
}

std::optional<NodeOutputs> Cache::load(const Hash128& key, const Registry& registry, std::string* warning,
                                       const std::vector<std::string>* only_types) const {
  if (!enabled()) return std::nullopt;
  fs::path p = entry_path(key);
  MappedFile file(p);
  if (file.error()) {
    if (file.error() != ENOENT && warning)
      *warning = "cache entry " + p.string() + " cannot be read (" + sys_error(file.error()) + "); recomputing";
    return std::nullopt;
  }
  std::string_view bytes = file.view();
  std::error_code ec;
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
    touch(key);  // LRU for gc
    return out;
  } catch (const std::bad_alloc&) {
    throw;  // out of memory is not damage: the entry stays
  } catch (const std::exception& e) {
    return discard(e.what());
  }
}

bool Cache::verify(const Hash128& key, std::string* warning) const {
  if (!enabled()) return false;
  fs::path p = entry_path(key);
  MappedFile file(p);
  if (file.error()) {
    if (file.error() != ENOENT && warning)
      *warning = "cache entry " + p.string() + " cannot be read (" + sys_error(file.error()) + "); recomputing";
    return false;
  }
  std::string_view bytes = file.view();
  try {
    BinaryReader r(bytes);
    Header h = check(bytes, r);
    if (h.key != key) throw IoError("stored under another key");
  } catch (const std::exception& e) {
    if (warning) *warning = "cache entry " + p.string() + " is damaged (" + e.what() + "); discarded, recomputing";
    std::error_code ec;
    fs::remove(p, ec);
    return false;
  }
  touch(key);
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

  const fs::path p = entry_path(key);
  static std::atomic<unsigned> counter{0};
  // A concurrent `cache clear` may remove the shard folder between any two steps: each
  // ENOENT starts over (a few times), anything else is reported with the path.
  for (int attempt = 0;; ++attempt) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    fs::path tmp = p;
    tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    int err = fd < 0 ? errno : 0;
    if (fd >= 0) {
      if (!write_all(fd, bytes.data(), bytes.size())) err = errno;
      if (::close(fd) != 0 && !err) err = errno;  // network storage reports late errors here
      if (!err && ::rename(tmp.c_str(), p.c_str()) != 0) err = errno;
      if (err) ::unlink(tmp.c_str());
    }
    if (!err) return;
    if (err == ENOENT && attempt < 3) continue;
    throw IoError((fd < 0 ? tmp : p).string() + ": cannot store the cache entry of node '" + node_id +
                  "': " + sys_error(err) +
                  (err == ENOSPC || err == EDQUOT ? " (free space there, or point --cache-dir elsewhere)"
                   : err == EROFS || err == EACCES || err == EPERM
                       ? " (the cache folder is not writable: use --cache-dir or --no-cache)"
                       : ""));
  }
}

std::vector<CacheEntryInfo> Cache::list() const {
  std::vector<CacheEntryInfo> out;
  if (!enabled()) return out;
  walk_files(dir_, [&](const fs::path& file) {
    if (file.extension() != ".entry" || is_temporary(file)) return;
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) return;  // removed meanwhile
    CacheEntryInfo info;
    info.file = file;
    info.bytes = std::uint64_t(st.st_size);
    std::error_code ec;
    info.last_used = fs::last_write_time(file, ec);
    if (ec) return;
    MappedFile mapped(file);
    if (mapped.error() == ENOENT) return;
    std::string_view bytes = mapped.view();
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
  });
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.file < b.file; });
  return out;
}

std::uint64_t Cache::size_bytes() const {
  std::uint64_t total = 0;
  if (!enabled()) return 0;
  walk_files(dir_, [&](const fs::path& file) {
    struct stat st {};
    if (::stat(file.c_str(), &st) == 0) total += std::uint64_t(st.st_size);
  });
  return total;
}

void Cache::clear() const {
  std::error_code ec;
  if (!enabled() || !fs::is_directory(dir_, ec)) return;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    // only what the cache itself writes: two-hex-digit shard folders (leases stay: their
    // owners are running)
    auto name = it->path().filename().string();
    std::error_code fe;
    if (name.size() == 2 && it->is_directory(fe)) fs::remove_all(it->path(), fe);
  }
}

namespace {
fs::path lease_dir(const fs::path& cache_dir) { return cache_dir / "leases"; }

// A lease whose lock can be taken belongs to a process that is gone.
bool lease_is_live(const fs::path& file) {
  int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  bool live = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return live;
}
}  // namespace

std::set<std::string> Cache::leased_keys() const {
  std::set<std::string> keys;
  std::error_code ec;
  if (!enabled()) return keys;
  for (fs::directory_iterator it(lease_dir(dir_), ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path f = it->path();
    if (f.extension() != ".lease" || !lease_is_live(f)) continue;
    std::ifstream in(f);
    std::string line;
    while (std::getline(in, line))
      if (line.size() == 32) keys.insert(line);
  }
  return keys;
}

std::size_t Cache::gc(std::uint64_t max_bytes, std::chrono::seconds grace) const {
  std::size_t removed = 0;
  std::error_code ec;
  if (!enabled() || !fs::is_directory(dir_, ec)) return 0;
  // The moment the leases are read: an entry a process leases after it is touched after it,
  // so "used since then" below protects it too.
  const auto now = fs::file_time_type::clock::now();
  const std::set<std::string> leased = leased_keys();
  // Leases of processes that are gone, and temporaries older than any write takes.
  for (fs::directory_iterator it(lease_dir(dir_), ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path f = it->path();
    std::error_code fe;
    auto t = fs::last_write_time(f, fe);
    if (fe) continue;
    if ((f.extension() == ".lease" && now - t > std::chrono::seconds(5) && !lease_is_live(f)) ||
        (is_temporary(f) && now - t > std::chrono::minutes(10)))
      if (fs::remove(f, fe)) ++removed;
  }
  walk_files(dir_, [&](const fs::path& file) {
    if (!is_temporary(file)) return;
    std::error_code fe;
    auto t = fs::last_write_time(file, fe);
    if (!fe && now - t > std::chrono::minutes(10) && fs::remove(file, fe)) ++removed;
  });
  auto entries = list();
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.last_used < b.last_used; });
  std::uint64_t total = 0;
  for (const auto& e : entries) total += e.bytes;
  for (const auto& e : entries) {
    if (total <= max_bytes) break;
    if (e.last_used > now - grace) continue;
    if (leased.count(e.file.stem().string())) continue;
    std::error_code fe;
    if (fs::remove(e.file, fe)) {
      total -= e.bytes;
      ++removed;
    }
  }
  return removed;
}

// --- leases --------------------------------------------------------------------------------

CacheLease::CacheLease(const Cache& cache) {
  if (!cache.enabled()) return;
  static std::atomic<unsigned> counter{0};
  const fs::path dir = lease_dir(cache.dir());
  std::error_code ec;
  fs::create_directories(dir, ec);
  char host[256] = "host";
  ::gethostname(host, sizeof host - 1);
  const std::string name = std::string(host) + "." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  // Locked before it is visible under its .lease name, so gc never sees it unlocked.
  const fs::path tmp = dir / (name + ".tmp.lease-being-made");
  file_ = dir / (name + ".lease");
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0 || ::rename(tmp.c_str(), file_.c_str()) != 0) {
    ::close(fd);
    ::unlink(tmp.c_str());
    return;
  }
  fd_ = fd;
}

CacheLease::~CacheLease() {
  if (fd_ < 0) return;
  ::unlink(file_.c_str());
  ::close(fd_);
}

void CacheLease::hold(const Hash128& key) {
  if (fd_ < 0) return;
  std::lock_guard lock(m_);
  if (!held_.insert(key).second) return;
  const std::string line = key.hex() + "\n";
  if (!write_all(fd_, line.data(), line.size())) {
    // a full disk: the lease no longer protects; gc's grace period still does
  }
}

}  // namespace patina
