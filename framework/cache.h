#pragma once
//! Content-addressed cache of node outputs (docs/framework.md, "Cache"). One entry per node
//! run: the key is XXH3-128 over (node type, version, canonical params, input keys). Entries
//! are written to a temporary file and renamed (atomic); each ends with a checksum verified on
//! read. A corrupt or truncated entry is reported, removed and treated as a miss.
//!
//! Several processes may share one cache folder (local or network storage): publication is a
//! rename, so readers never see a partial entry and two writers of one key leave one entry;
//! no lock is held across a computation. A running process holds a lease (CacheLease) on the
//! entries it will read or write, and `gc` leaves leased and recently used entries alone.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "framework/hash.h"
#include "framework/node.h"

namespace patina {

class Registry;

struct CacheEntryInfo {
  Hash128 key;
  std::string node_type;
  std::string node_id;  //!< id in the graph that wrote it (informational)
  std::uint64_t bytes = 0;
  std::filesystem::file_time_type last_used;
  std::filesystem::path file;
};

//! The cache folder a graph uses unless told otherwise: `.patina-cache` beside the graph file
//! (the CLI's default and the Python module's, so both share it).
std::filesystem::path default_cache_dir(const std::filesystem::path& graph_file);

class Cache {
 public:
  //! An empty dir disables caching (every lookup misses, nothing is stored).
  explicit Cache(std::filesystem::path dir);
  const std::filesystem::path& dir() const { return dir_; }
  bool enabled() const { return !dir_.empty(); }

  bool contains(const Hash128& key) const;
  //! Loads the outputs stored under key. Returns nullopt on a miss. A damaged entry is
  //! deleted, `warning` says why, and nullopt is returned.
  //! With `only_types`, decodes just the outputs of those value types (the rest is still
  //! checksummed, not decoded): the reports need a node's Metrics, not its meshes.
  std::optional<NodeOutputs> load(const Hash128& key, const Registry& registry,
                                  std::string* warning = nullptr,
                                  const std::vector<std::string>* only_types = nullptr) const;
  //! Checks an entry's checksum without decoding it. A damaged entry is deleted and
  //! `warning` says why; returns false then (and on a miss).
  bool verify(const Hash128& key, std::string* warning = nullptr) const;
  //! Marks the entry as used now (gc's LRU order and grace period); false if it is absent.
  bool touch(const Hash128& key) const;
  //! Writes atomically (temporary file + rename). Throws IoError naming the path and the
  //! system's reason (disk full, read-only, no permission), or when a value's type cannot be
  //! serialized; the cache is left as it was.
  void store(const Hash128& key, const std::string& node_type, const std::string& node_id,
             const NodeOutputs& outputs, const Registry& registry) const;

  std::filesystem::path entry_path(const Hash128& key) const;
  std::vector<CacheEntryInfo> list() const;
  std::uint64_t size_bytes() const;
  void clear() const;
  //! Removes stale temporary files and leases of processes that are gone, then least
  //! recently used entries until the cache is at most max_bytes. Entries held by a live lease,
  //! and entries used or written less than `grace` ago, are kept whatever their size (so a
  //! concurrent run never loses what it is about to read or has just written). Returns the
  //! number of files removed.
  std::size_t gc(std::uint64_t max_bytes, std::chrono::seconds grace = std::chrono::seconds(60)) const;
  //! The keys named by the leases of running processes (for gc and tests).
  std::set<std::string> leased_keys() const;

 private:
  std::filesystem::path dir_;
};

//! A running process's claim on cache entries, kept in `DIR/leases/` as a file that lists
//! their keys and is locked (flock) for as long as the process lives: the lock, not a process
//! id, tells gc that the owner still runs, so a lease of a killed process is recognised and
//! removed on any host that shares the folder. Does nothing for a disabled cache; a lease that
//! cannot be written (read-only cache) degrades to none, gc's grace period still applies.
class CacheLease {
 public:
  explicit CacheLease(const Cache& cache);
  ~CacheLease();
  CacheLease(const CacheLease&) = delete;
  CacheLease& operator=(const CacheLease&) = delete;
  //! Adds a key; call before reading or writing its entry.
  void hold(const Hash128& key);
  bool active() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  std::filesystem::path file_;
  std::mutex m_;
  std::set<Hash128> held_;
};

}  // namespace patina
