#pragma once
// Storage for the engine's per-particle and per-pair arrays: std::vector with an allocator that
// backs large arrays (>= 2 MiB) with transparent huge pages.
//
// Why: at 1e6 beads the arrays span ~700 MB, and the pair loop's partner reads then miss the TLB
// on 4 KiB pages (measured: +39 % per bead-step at 1e6 against 1e5, +-8 % with huge pages; see
// docs/performance.md). A large block is allocated 2 MiB aligned, rounded up to whole 2 MiB, and
// marked madvise(MADV_HUGEPAGE) before its first touch, so that the kernel backs it with 2 MiB
// pages where /sys/kernel/mm/transparent_hugepage/enabled is "always" or "madvise" (Debian's
// default). Where the kernel refuses, the block simply stays on 4 KiB pages: nothing else changes.
// Small arrays use plain malloc.
#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace dem {

namespace detail {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
/// Allocates `bytes` (huge-page backed when large); throws std::bad_alloc when out of memory.
void* allocate_big(std::size_t bytes);
inline void free_big(void* p) noexcept { std::free(p); }
}  // namespace detail

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(detail::allocate_big(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t) noexcept { detail::free_big(p); }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept { return false; }
};

/// A per-particle or per-pair array of the engine.
template <class T>
using BigArray = std::vector<T, HugePageAllocator<T>>;

/// Storage of `capacity` T, left uninitialised (its pages are first touched where they are
/// written, so a buffer sized for the worst case costs memory only for what is used). For plain
/// values (structs of doubles and Eigen fixed-size vectors) that are written before they are
/// read; nothing is constructed or destroyed. Growing discards the contents.
template <class T>
class RawArray {
  static_assert(std::is_trivially_destructible_v<T>, "RawArray holds plain values");

 public:
  RawArray() = default;
  RawArray(const RawArray&) = delete;
  RawArray& operator=(const RawArray&) = delete;
  RawArray(RawArray&& o) noexcept { swap(o); }
  RawArray& operator=(RawArray&& o) noexcept { swap(o); return *this; }
  ~RawArray() { detail::free_big(data_); }
  /// Makes room for at least n elements (n plus an eighth when it grows); the contents are lost
  /// when it grows.
  void reserve_discard(std::size_t n) {
    if (n <= cap_ && data_) return;
    const std::size_t c = n + n / 8 + 1;
    T* fresh = static_cast<T*>(detail::allocate_big(c * sizeof(T)));
    detail::free_big(data_);
    data_ = fresh;
    cap_ = c;
  }
  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t capacity() const { return cap_; }
  void swap(RawArray& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(cap_, o.cap_);
  }

 private:
  T* data_ = nullptr;
  std::size_t cap_ = 0;
};

}  // namespace dem
