#pragma once
// Little-endian binary encoding of the prior library's payloads, with bounds-checked reading.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "infermod/base/error.h"

namespace infermod::detail {

/// 64-bit FNV-1a over bytes, continuing from h.
inline std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// The library files are written and read on little-endian machines (x86-64, arm64); values are
// copied as they are in memory.
class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof(T));
  }
  void put_bytes(const void* data, std::size_t size) { bytes_.append(static_cast<const char*>(data), size); }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    put_bytes(s.data(), s.size());
  }
  template <typename T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) put_bytes(v.data(), v.size() * sizeof(T));
  }
  /// A dense Eigen matrix with its rows and columns.
  template <typename M>
  void put_matrix(const M& m) {
    put<std::int64_t>(m.rows());
    put<std::int64_t>(m.cols());
    if (m.size() > 0) put_bytes(m.data(), static_cast<std::size_t>(m.size()) * sizeof(typename M::Scalar));
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(const char* data, std::size_t size, std::string what) : p_(data), end_(data + size), what_(std::move(what)) {}
  template <typename T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  void get_bytes(void* out, std::size_t size) {
    need(size);
    if (size) std::memcpy(out, p_, size);
    p_ += size;
  }
  std::string get_string() {
    const auto n = count(1);
    std::string s(n, '\0');
    get_bytes(s.data(), n);
    return s;
  }
  template <typename T>
  std::vector<T> get_vector() {
    const auto n = count(sizeof(T));
    std::vector<T> v(n);
    get_bytes(v.data(), n * sizeof(T));
    return v;
  }
  template <typename M>
  void get_matrix(M& m) {
    const auto rows = get<std::int64_t>(), cols = get<std::int64_t>();
    INFERMOD_CHECK(rows >= 0 && cols >= 0 && (M::ColsAtCompileTime < 0 || cols == M::ColsAtCompileTime),
                   what_ << ": bad matrix shape " << rows << " x " << cols);
    INFERMOD_CHECK(cols == 0 || static_cast<std::uint64_t>(rows) <= remaining() / (sizeof(typename M::Scalar) * cols),
                   what_ << ": truncated (a " << rows << " x " << cols << " array does not fit)");
    m.resize(rows, cols);
    get_bytes(m.data(), static_cast<std::size_t>(rows * cols) * sizeof(typename M::Scalar));
  }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  void need(std::size_t n) const { INFERMOD_CHECK(remaining() >= n, what_ << ": truncated"); }
  std::size_t count(std::size_t element) {
    const auto n = get<std::uint64_t>();
    INFERMOD_CHECK(n <= remaining() / element, what_ << ": truncated (a count of " << n << " does not fit)");
    return static_cast<std::size_t>(n);
  }
  const char* p_;
  const char* end_;
  std::string what_;
};

}  // namespace infermod::detail
