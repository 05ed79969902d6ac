#include "big_buffer.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace forcescape::io::detail {

namespace {
constexpr std::size_t kHuge = std::size_t{2} << 20;
constexpr std::size_t kMapFrom = std::size_t{1} << 20;  // smaller: calloc
}  // namespace

BigBuffer::BigBuffer(std::size_t bytes) {
  if (bytes == 0) return;
#if defined(__linux__) && defined(MAP_ANONYMOUS)
  if (bytes >= kMapFrom) {
    // Round up to whole 2 MB pages and map one more, to place them on a 2 MB boundary.
    const std::size_t len = (bytes + kHuge - 1) / kHuge * kHuge;
    if (len >= bytes && len + kHuge > len) {
      void* m = ::mmap(nullptr, len + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (m != MAP_FAILED) {
        const auto a = reinterpret_cast<std::uintptr_t>(m);
        char* p = reinterpret_cast<char*>((a + kHuge - 1) & ~(std::uintptr_t{kHuge} - 1));
#if defined(MADV_HUGEPAGE)
        ::madvise(p, len, MADV_HUGEPAGE);
#endif
        map_ = m;
        map_len_ = len + kHuge;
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

BigBuffer::~BigBuffer() {
#if defined(__linux__) && defined(MAP_ANONYMOUS)
  if (map_) {
    ::munmap(map_, map_len_);
    return;
  }
#endif
  std::free(data_);
}

void BigBuffer::swap(BigBuffer& o) noexcept {
  std::swap(data_, o.data_);
  std::swap(size_, o.size_);
  std::swap(map_, o.map_);
  std::swap(map_len_, o.map_len_);
}

void BigBuffer::grow(std::size_t bytes, std::size_t keep) {
  if (bytes <= size_) return;
  BigBuffer n(bytes);
  if (keep > size_) keep = size_;
  if (keep) std::memcpy(n.data_, data_, keep);
  swap(n);
}

std::size_t huge_capacity(std::size_t n, std::size_t elem_size) {
  constexpr std::size_t kHeader = 64;  // more than glibc's chunk header and alignment
  if (elem_size == 0 || n > (SIZE_MAX - 2 * kHuge) / elem_size) return n;
  const std::size_t bytes = n * elem_size;
  if (bytes < kHuge / 2) return n;
  const std::size_t pages = (bytes + kHeader + kHuge - 1) / kHuge;
  return std::max(n, (pages * kHuge - kHeader) / elem_size);
}

void advise_huge_storage(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (p == nullptr || bytes < kHuge / 2) return;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t block = a & ~(std::uintptr_t{kHuge} - 1);
  // Storage that starts within a page after a 2 MB boundary: the block glibc mapped for
  // it (huge_capacity), advised whole. Otherwise the 2 MB blocks inside it.
  const std::uintptr_t lo = (a - block < 4096) ? block : (a + kHuge - 1) & ~(std::uintptr_t{kHuge} - 1);
  const std::uintptr_t hi = (a + bytes + 4095) & ~(std::uintptr_t{4095});
  const std::uintptr_t hi_huge = (lo == block) ? hi : (a + bytes) & ~(std::uintptr_t{kHuge} - 1);
  if (hi_huge <= lo) return;
  ::madvise(reinterpret_cast<void*>(lo), hi_huge - lo, MADV_HUGEPAGE);
  if (lo == block) {
    // malloc wrote its chunk header into the first page before the advice, so that 2 MB
    // block already has a page table of small pages and would fault page by page: make
    // it one huge page now (MADV_COLLAPSE, Linux 6.1; elsewhere an error, ignored).
    constexpr int kCollapse = 25;  // MADV_COLLAPSE, absent from older headers
    ::madvise(reinterpret_cast<void*>(lo), kHuge, kCollapse);
  }
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace forcescape::io::detail
