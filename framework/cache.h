#pragma once
//! Content-addressed cache of node outputs (DESIGN.md section 3). One entry per node run:
//! the key is XXH3-128 over (node type, version, canonical params, input keys). Entries are
//! written to a temporary file and renamed (atomic); each ends with a checksum verified on
//! read. A corrupt or truncated entry is reported, removed and treated as a miss.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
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
  //! Writes atomically (temporary file + rename). Values whose type cannot be serialized
  //! throw IoError.
  void store(const Hash128& key, const std::string& node_type, const std::string& node_id,
             const NodeOutputs& outputs, const Registry& registry) const;

  std::filesystem::path entry_path(const Hash128& key) const;
  std::vector<CacheEntryInfo> list() const;
  std::uint64_t size_bytes() const;
  void clear() const;
  //! Removes stale temporary files, then least recently used entries until the cache is at
  //! most max_bytes. Returns the number of files removed.
  std::size_t gc(std::uint64_t max_bytes) const;

 private:
  std::filesystem::path dir_;
};

}  // namespace patina
