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

}  // namespace dem
