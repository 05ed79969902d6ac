// Transparent huge pages for the engine's large, short-lived arrays.
//
// On the virtual machines this runs on, a page fault costs a few microseconds: a
// 2048^2 frame's label, record and point arrays (about 80 MB touched once) took ~20,000
// faults, as long as the persistence computation itself. Advising the kernel to back
// them with 2 MB pages (THP in "madvise" mode, Debian's default) cuts that to a few dozen.
// Advice only: where THP is off or unavailable nothing changes but the speed.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace forcescape::topology::detail {

inline void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  if (p == nullptr || bytes < 2 * kHuge) return;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (a + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t hi = (a + bytes) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// v.reserve(n), with the new storage advised before anything touches it.
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace forcescape::topology::detail
