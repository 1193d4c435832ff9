/* An allocator for the lattice's population arrays that asks the kernel for 2 MiB pages.

   A step streams through 19 arrays per component (38 with two buffers), each touched a row
   at a time; with 4 KiB pages every row crosses dozens of pages and the walk is bounded by
   address translation rather than by memory bandwidth. Where transparent huge pages are
   available on request (Linux's default "madvise" mode), marking the arrays MADV_HUGEPAGE
   before their first touch removes that: measured on a 64^3 periodic box (2026-12-21),
   the single-component step went from 45 to 63 MLUPS and two Shan-Chen components from
   11.1 to 12.4. numpy does the same for its large arrays, so the lbmpy figures in
   `make bench` already had it. Small arrays (under 4 MiB) are left to the ordinary heap:
   rounding them up to a huge page would only waste memory. */
#ifndef FLUIDS_CORE_LB_PAGE_ALLOCATOR_H
#define FLUIDS_CORE_LB_PAGE_ALLOCATOR_H

#include <cstddef>
#include <cstdlib>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace fluids::lb {

template <class T> struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t(2) << 20;
  HugePageAllocator() = default;
  template <class U> HugePageAllocator(const HugePageAllocator<U> &) {}

  T *allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < 2 * kHugePage) {
      void *p = std::malloc(bytes > 0 ? bytes : 1);
      if (!p) throw std::bad_alloc();
      return static_cast<T *>(p);
    }
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void *p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without THP the pages stay small
#endif
    return static_cast<T *>(p);
  }
  void deallocate(T *p, std::size_t) { std::free(p); }
  template <class U> bool operator==(const HugePageAllocator<U> &) const { return true; }
  template <class U> bool operator!=(const HugePageAllocator<U> &) const { return false; }
};

}  // namespace fluids::lb

#endif
