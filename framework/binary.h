#pragma once
//! Little binary writer/reader for versioned value serialization (cache entries).
//! The reader checks every bound and throws IoError instead of reading past the end.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "framework/errors.h"

namespace patina {

class BinaryWriter {
 public:
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void pod(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  void u32(std::uint32_t v) { pod(v); }
  void u64(std::uint64_t v) { pod(v); }
  void i64(std::int64_t v) { pod(v); }
  void f64(double v) { pod(v); }
  void str(std::string_view s) {
    u64(s.size());
    buf_.append(s.data(), s.size());
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void vec(const std::vector<T>& v) {
    u64(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  const std::string& data() const { return buf_; }
  std::string take() { return std::move(buf_); }

 private:
  std::string buf_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::string_view data) : data_(data) {}
  template <class T>
    requires std::is_trivially_copyable_v<T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::uint32_t u32() { return pod<std::uint32_t>(); }
  std::uint64_t u64() { return pod<std::uint64_t>(); }
  std::int64_t i64() { return pod<std::int64_t>(); }
  double f64() { return pod<double>(); }
  std::string str() { return std::string(view()); }
  //! Like str(), without copying: valid as long as the reader's data.
  std::string_view view() {
    auto n = u64();
    need(n);
    std::string_view s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  std::vector<T> vec() {
    auto n = u64();
    if (n > (data_.size() - pos_) / (sizeof(T) ? sizeof(T) : 1)) throw IoError("binary data truncated (vector)");
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  //! A count of items that take at least min_bytes each (> 0) in what follows: \throw IoError
  //! when the data left cannot hold that many, so that a corrupt count never sizes a container.
  std::uint64_t count(std::size_t min_bytes, const char* what = "items") {
    const auto n = u64();
    if (n > (data_.size() - pos_) / min_bytes)
      throw IoError("binary data truncated (" + std::to_string(n) + " " + what + " of at least " +
                    std::to_string(min_bytes) + " bytes, " + std::to_string(data_.size() - pos_) + " bytes left)");
    return n;
  }
  bool at_end() const { return pos_ == data_.size(); }

 private:
  void need(std::uint64_t n) const {
    if (n > data_.size() - pos_) throw IoError("binary data truncated");
  }
  std::string_view data_;
  std::size_t pos_ = 0;
};

}  // namespace patina
