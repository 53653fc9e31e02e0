#pragma once
// dem::io: the binary format of every checkpoint in this project (the engine's, dem/src/
// checkpoint.cpp; drag_study's study.ckpt; structural_response's case.ckpt; the coupling's state).
// Header-only, no deal.II.
//
// Format (what Writer writes and Reader reads back):
//   pod(x)     sizeof(T) raw bytes of x
//   vec(v)     uint64 element count n, then n * sizeof(T) raw bytes
//   str(s)     uint64 byte count n, then the n bytes
//   list(v, f) uint64 element count n, then whatever f writes for each element, in order
// The bytes are the machine's: native endianness, sizes and struct layout, no padding control.
// A checkpoint is therefore readable only by a build of the same code on the same kind of machine
// (same architecture and compiler); it is not a portable or archival format.
//
// Reader throws dem::Error naming the checkpoint ("checkpoint '<name>' is truncated or unreadable"
// when the stream ends or fails, "... is corrupt" when a stored size exceeds the sanity limits:
// 2^36 elements for vec and list, 2^30 bytes for str).
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dem/types.h"

namespace dem::io {

/// What pod() and vec() may copy as raw bytes. Trivially copyable types, and types that own no
/// memory and have a plain layout (trivially destructible and standard layout): Eigen's
/// fixed-size vectors, and the engine's structs of them, are plain arrays of doubles but have
/// user-provided copy constructors, so they are not trivially copyable. Pointers never are.
template <class T>
inline constexpr bool is_plain_data_v =
    !std::is_pointer_v<T> &&
    (std::is_trivially_copyable_v<T> ||
     (std::is_trivially_destructible_v<T> && std::is_standard_layout_v<T>));

inline constexpr std::uint64_t kMaxElements = std::uint64_t(1) << 36;  ///< vec, list
inline constexpr std::uint64_t kMaxStringBytes = std::uint64_t(1) << 30;

/// Writes the format above to a stream. The stream's state is the caller's to check (after
/// close(), for a file: a full disk shows there).
class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}

  template <class T>
  void pod(const T& v) {
    static_assert(is_plain_data_v<T>, "dem::io::Writer::pod: T must be plain data");
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T, class A>
  void vec(const std::vector<T, A>& v) {
    static_assert(is_plain_data_v<T>, "dem::io::Writer::vec: T must be plain data");
    pod<std::uint64_t>(v.size());
    if (!v.empty())
      out_.write(reinterpret_cast<const char*>(v.data()), std::streamsize(sizeof(T) * v.size()));
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out_.write(s.data(), std::streamsize(s.size()));
  }
  /// The count, then f(x) for each element (f writes x with this Writer).
  template <class T, class F>
  void list(const std::vector<T>& v, F f) {
    pod<std::uint64_t>(v.size());
    for (const auto& x : v) f(x);
  }
  std::ostream& stream() { return out_; }

 private:
  std::ostream& out_;
};

/// Reads the format above; `name` (usually the file's path) is what the errors name.
class Reader {
 public:
  Reader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

  template <class T>
  void pod(T& v) {
    static_assert(is_plain_data_v<T>, "dem::io::Reader::pod: T must be plain data");
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    check();
  }
  template <class T, class A>
  void vec(std::vector<T, A>& v) {
    static_assert(is_plain_data_v<T>, "dem::io::Reader::vec: T must be plain data");
    v.resize(count(kMaxElements));
    if (!v.empty())
      in_.read(reinterpret_cast<char*>(v.data()), std::streamsize(sizeof(T) * v.size()));
    check();
  }
  void str(std::string& s) {
    s.resize(count(kMaxStringBytes));
    in_.read(s.data(), std::streamsize(s.size()));
    check();
  }
  /// Resizes v to the stored count, then f(x) for each element (f reads x with this Reader).
  template <class T, class F>
  void list(std::vector<T>& v, F f) {
    v.resize(count(kMaxElements));
    for (auto& x : v) f(x);
  }

  const std::string& name() const { return name_; }
  std::istream& stream() { return in_; }
  /// The errors this reader throws, for callers' own checks of what they read.
  [[noreturn]] void corrupt() const { throw Error("checkpoint '" + name_ + "' is corrupt"); }
  [[noreturn]] void truncated() const {
    throw Error("checkpoint '" + name_ + "' is truncated or unreadable");
  }

 private:
  void check() const {
    if (!in_) truncated();
  }
  std::uint64_t count(std::uint64_t limit) {
    std::uint64_t n = 0;
    pod(n);
    if (n > limit) corrupt();
    return n;
  }

  std::istream& in_;
  std::string name_;
};

}  // namespace dem::io
