// Memory for large, short-lived arrays: transparent huge pages and pre-faulted mappings.
// The one owner of this mechanism; the engine (topology/), the readers (io/) and the
// flag-complex buffers use it.
//
// Why: on the virtual machines this runs on a first-touch page fault costs ~10 us. A
// 2048^2 frame's scratch (~80 MB touched once) took ~20,000 faults, as long as the
// persistence computation; reading a 2.9 MB edge list into a std::string took ~700, as
// long as parsing it. Backed by 2 MB pages (THP "madvise" mode, Debian's default) the
// same memory faults a few dozen times; a mapping made with MAP_POPULATE faults none.
// All of it is advice: where THP or the flags are unavailable only the speed changes.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace forcescape::common {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Advises the whole 2 MB pages inside [p, p + bytes) (nothing under two huge pages).
inline void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (p == nullptr || bytes < 2 * kHugePage) return;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (a + kHugePage - 1) & ~(std::uintptr_t{kHugePage} - 1);
  const std::uintptr_t hi = (a + bytes) & ~(std::uintptr_t{kHugePage} - 1);
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// A capacity of at least n elements for which std::allocator gets whole 2 MB pages: a
// large block is rounded so that it is a whole number of 2 MB pages less a malloc
// header, which glibc serves with its own mmap of exactly that length, and Linux places
// such a mapping on a 2 MB boundary. Small blocks (< 1 MB) are left as they are.
inline std::size_t huge_capacity(std::size_t n, std::size_t elem_size) {
  constexpr std::size_t kHeader = 64;  // more than glibc's chunk header and alignment
  if (elem_size == 0 || n > (SIZE_MAX - 2 * kHugePage) / elem_size) return n;
  const std::size_t bytes = n * elem_size;
  if (bytes < kHugePage / 2) return n;
  const std::size_t pages = (bytes + kHeader + kHugePage - 1) / kHugePage;
  return std::max(n, (pages * kHugePage - kHeader) / elem_size);
}

// Advises the storage of a vector reserved with huge_capacity. Storage that starts
// within a page after a 2 MB boundary is the block glibc mapped for it: advised whole,
// and its first 2 MB collapsed into a huge page at once (malloc wrote its header there
// before the advice, so that block already has small pages). Otherwise (another malloc,
// a block from the heap) only the 2 MB pages inside the storage are advised.
inline void advise_huge_storage(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (p == nullptr || bytes < kHugePage / 2) return;
  constexpr std::uintptr_t kMask = ~(std::uintptr_t{kHugePage} - 1);
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t block = a & kMask;
  const std::uintptr_t lo = (a - block < 4096) ? block : (a + kHugePage - 1) & kMask;
  const std::uintptr_t hi = (a + bytes + 4095) & ~(std::uintptr_t{4095});
  const std::uintptr_t hi_huge = (lo == block) ? hi : (a + bytes) & kMask;
  if (hi_huge <= lo) return;
  ::madvise(reinterpret_cast<void*>(lo), hi_huge - lo, MADV_HUGEPAGE);
  if (lo == block) {
    constexpr int kCollapse = 25;  // MADV_COLLAPSE (Linux 6.1), absent from older headers
    ::madvise(reinterpret_cast<void*>(lo), kHugePage, kCollapse);  // elsewhere: an error, ignored
  }
#else
  (void)p;
  (void)bytes;
#endif
}

// v.reserve(n) or a little more (huge_capacity), the new storage advised before
// anything touches it.
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(huge_capacity(n, sizeof(T)));
  advise_huge_storage(v.data(), v.capacity() * sizeof(T));
}

// An anonymous private mapping of `bytes`, its pages faulted in at once when `populate`
// (MAP_POPULATE), or nullptr where mappings are unavailable or it failed. Free with
// unmap_pages(p, bytes).
inline void* map_pages(std::size_t bytes, bool populate) {
#if defined(__linux__) && defined(MAP_ANONYMOUS) && defined(MAP_POPULATE)
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | (populate ? MAP_POPULATE : 0), -1, 0);
  return p == MAP_FAILED ? nullptr : p;
#else
  (void)bytes;
  (void)populate;
  return nullptr;
#endif
}
inline void unmap_pages(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MAP_ANONYMOUS)
  ::munmap(p, bytes);
#else
  (void)p;
  (void)bytes;
#endif
}

// Faults in the whole pages of [p, p + bytes) now (MADV_POPULATE_WRITE, Linux 5.14; an
// error elsewhere, ignored). Nothing under `min_bytes`.
inline void populate_pages(void* p, std::size_t bytes, std::size_t min_bytes = 0) {
#if defined(__linux__)
  constexpr int kPopulateWrite = 23;  // MADV_POPULATE_WRITE, absent from older headers
  constexpr std::uintptr_t kPage = 4096;
  if (p == nullptr || bytes < min_bytes) return;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (a + kPage - 1) & ~(kPage - 1), hi = (a + bytes) & ~(kPage - 1);
  if (hi > lo) (void)::madvise(reinterpret_cast<void*>(lo), hi - lo, kPopulateWrite);
#else
  (void)p;
  (void)bytes;
  (void)min_bytes;
#endif
}

// Zero-filled scratch bytes (a file's text, a sort table). From 1 MB up, its own
// mapping rounded up to whole 2 MB pages, placed on a 2 MB boundary and advised
// MADV_HUGEPAGE (it faults in a couple of huge pages); smaller ones come from calloc.
class BigBuffer {
 public:
  BigBuffer() = default;
  explicit BigBuffer(std::size_t bytes) {  // throws std::bad_alloc
    if (bytes == 0) return;
#if defined(__linux__) && defined(MAP_ANONYMOUS)
    constexpr std::size_t kMapFrom = std::size_t{1} << 20;
    if (bytes >= kMapFrom) {
      // Whole 2 MB pages, and one more to move the start onto a 2 MB boundary.
      const std::size_t len = (bytes + kHugePage - 1) / kHugePage * kHugePage;
      if (len >= bytes && len + kHugePage > len) {
        void* m = ::mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m != MAP_FAILED) {
          const auto a = reinterpret_cast<std::uintptr_t>(m);
          char* p = reinterpret_cast<char*>((a + kHugePage - 1) & ~(std::uintptr_t{kHugePage} - 1));
#if defined(MADV_HUGEPAGE)
          ::madvise(p, len, MADV_HUGEPAGE);
#endif
          map_ = m;
          map_len_ = len + kHugePage;
          data_ = p;
          size_ = bytes;
          return;
        }
      }
    }
#endif
    data_ = static_cast<char*>(std::calloc(bytes, 1));
    if (!data_) throw std::bad_alloc();
    size_ = bytes;
  }
  BigBuffer(BigBuffer&& o) noexcept { swap(o); }
  BigBuffer& operator=(BigBuffer&& o) noexcept {
    BigBuffer tmp(static_cast<BigBuffer&&>(o));
    swap(tmp);
    return *this;
  }
  BigBuffer(const BigBuffer&) = delete;
  BigBuffer& operator=(const BigBuffer&) = delete;
  ~BigBuffer() {
    if (map_) unmap_pages(map_, map_len_);
    else std::free(data_);
  }

  char* data() const { return data_; }
  std::size_t size() const { return size_; }
  // A larger buffer holding the first `keep` bytes of this one (the rest zero).
  void grow(std::size_t bytes, std::size_t keep) {
    if (bytes <= size_) return;
    BigBuffer n(bytes);
    if (keep > size_) keep = size_;
    if (keep) std::memcpy(n.data_, data_, keep);
    swap(n);
  }

 private:
  void swap(BigBuffer& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(map_, o.map_);
    std::swap(map_len_, o.map_len_);
  }
  char* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;  // the mapping (nullptr: data_ is from calloc)
  std::size_t map_len_ = 0;
};

}  // namespace forcescape::common
