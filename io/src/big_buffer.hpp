// Zero-filled scratch memory for the readers' large, short-lived arrays (a file's text,
// the duplicate-edge table), backed by transparent huge pages where the kernel allows.
//
// On the virtual machines this runs on a first-touch page fault costs ~10 us: reading a
// 2.9 MB edge list into a std::string took ~700 faults, as long as parsing it. A buffer
// of 1 MB or more is its own anonymous mapping, 2 MB-aligned and advised MADV_HUGEPAGE
// (THP "madvise" mode, Debian's default), so it faults in a couple of 2 MB pages; smaller
// ones come from calloc. Advice only: where THP is off nothing changes but the speed.
// (topology/src/huge_pages.hpp does the same for the engine's arrays.)
#pragma once
#include <cstddef>
#include <vector>

namespace forcescape::io::detail {

class BigBuffer {
 public:
  BigBuffer() = default;
  explicit BigBuffer(std::size_t bytes);  // zero-filled; throws std::bad_alloc
  BigBuffer(BigBuffer&& o) noexcept { swap(o); }
  BigBuffer& operator=(BigBuffer&& o) noexcept {
    BigBuffer tmp(static_cast<BigBuffer&&>(o));
    swap(tmp);
    return *this;
  }
  BigBuffer(const BigBuffer&) = delete;
  BigBuffer& operator=(const BigBuffer&) = delete;
  ~BigBuffer();

  char* data() const { return data_; }
  std::size_t size() const { return size_; }
  // A larger buffer holding the first `keep` bytes of this one (the rest zero).
  void grow(std::size_t bytes, std::size_t keep);

 private:
  void swap(BigBuffer& o) noexcept;
  char* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;  // the mapping (nullptr: data_ is from calloc)
  std::size_t map_len_ = 0;
};

// v.reserve(n) or a little more, with its storage advised MADV_HUGEPAGE before anything
// touches it. std::allocator decides where the storage is; to give it whole 2 MB pages,
// a large capacity is rounded so that the block is a whole number of 2 MB pages less a
// malloc header: glibc serves such a block with its own mmap of exactly that length, which
// Linux places on a 2 MB boundary. Where that does not hold (another malloc, the block
// came from the heap) only 2 MB-aligned blocks inside the storage are advised.
void advise_huge_storage(void* p, std::size_t bytes);
std::size_t huge_capacity(std::size_t n, std::size_t elem_size);
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(huge_capacity(n, sizeof(T)));
  advise_huge_storage(v.data(), v.capacity() * sizeof(T));
}

}  // namespace forcescape::io::detail
