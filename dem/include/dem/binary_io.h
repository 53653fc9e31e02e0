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
// 2^36 elements for vec and list, 2^30 bytes for str). A count that the rest of the stream cannot
// hold is "truncated" before anything is allocated (a stream that cannot tell its size, a pipe,
// is read in steps of 1 MiB, a list element by element): a corrupt count never allocates more
// than the bytes present.
#include <algorithm>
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
/// Reader grows a vector or string by at most this many bytes per read from a stream of unknown
/// size.
inline constexpr std::uint64_t kChunkBytes = std::uint64_t(1) << 20;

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
  Reader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) { find_end(); }

  template <class T>
  void pod(T& v) {
    static_assert(is_plain_data_v<T>, "dem::io::Reader::pod: T must be plain data");
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    check();
  }
  template <class T, class A>
  void vec(std::vector<T, A>& v) {
    static_assert(is_plain_data_v<T>, "dem::io::Reader::vec: T must be plain data");
    const std::uint64_t n = count(kMaxElements, sizeof(T));
    v.clear();
    // at once where the stream's size vouched for the count, else in steps (see count())
    const std::uint64_t step = known_end_ ? n : std::max<std::uint64_t>(1, kChunkBytes / sizeof(T));
    for (std::uint64_t done = 0; done < n;) {
      const std::uint64_t k = std::min(step, n - done);
      v.resize(done + k);
      in_.read(reinterpret_cast<char*>(v.data() + done), std::streamsize(sizeof(T) * k));
      check();
      done += k;
    }
  }
  void str(std::string& s) {
    const std::uint64_t n = count(kMaxStringBytes, 1);
    s.clear();
    const std::uint64_t step = known_end_ ? n : kChunkBytes;
    for (std::uint64_t done = 0; done < n;) {
      const std::uint64_t k = std::min(step, n - done);
      s.resize(done + k);
      in_.read(s.data() + done, std::streamsize(k));
      check();
      done += k;
    }
  }
  /// The stored count of elements, each default-constructed and then read by f(x) (f reads x
  /// with this Reader); v grows one element at a time, as the stream yields them.
  template <class T, class F>
  void list(std::vector<T>& v, F f) {
    const std::uint64_t n = count(kMaxElements, 0);
    v.clear();
    for (std::uint64_t k = 0; k < n; ++k) f(v.emplace_back());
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
  /// A stored count of elements of `bytes` bytes each. Where the stream tells its size (a file),
  /// a count whose bytes the rest of the stream cannot hold is "truncated" before anything is
  /// allocated; where it cannot (a pipe), vec and str read in steps of kChunkBytes, so memory
  /// grows only with the bytes that arrive.
  std::uint64_t count(std::uint64_t limit, std::uint64_t bytes) {
    std::uint64_t n = 0;
    pod(n);
    if (n > limit) corrupt();
    if (known_end_ && bytes > 0) {
      const std::streamoff here = in_.tellg();
      if (here < 0 || here > end_ || n > std::uint64_t(end_ - here) / bytes) truncated();
    }
    return n;
  }
  void find_end() {
    const std::streampos here = in_.tellg();
    if (here < 0) return;
    if (in_.seekg(0, std::ios::end)) {
      end_ = in_.tellg();
      known_end_ = end_ >= 0;
    }
    in_.clear();
    in_.seekg(here);
    if (!in_) known_end_ = false;
  }

  std::istream& in_;
  std::string name_;
  std::streamoff end_ = -1;
  bool known_end_ = false;
};

}  // namespace dem::io
