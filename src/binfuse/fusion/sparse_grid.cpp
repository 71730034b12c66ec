#include "binfuse/fusion/sparse_grid.h"

#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace binfuse::fusion::detail {

#if defined(__linux__)

void* allocate_chunk(size_t bytes) {
  // Map one alignment more than needed and unmap the unaligned head and the tail.
  const size_t mapped = bytes + kChunkAlignment;
  void* p = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<uintptr_t>(p);
  const uintptr_t aligned = (start + kChunkAlignment - 1) / kChunkAlignment * kChunkAlignment;
  if (aligned > start) munmap(p, aligned - start);
  const uintptr_t end = aligned + bytes, mapped_end = start + mapped;
  if (mapped_end > end) munmap(reinterpret_cast<void*>(end), mapped_end - end);
#if defined(MADV_HUGEPAGE)
  // bytes is whole huge pages; a refusal leaves ordinary pages (only the first touch is slower).
  (void)madvise(reinterpret_cast<void*>(aligned), bytes, MADV_HUGEPAGE);
#endif
  return reinterpret_cast<void*>(aligned);
}

void free_chunk(void* p, size_t bytes) noexcept {
  if (p != nullptr) munmap(p, bytes);
}

#else

void* allocate_chunk(size_t bytes) { return ::operator new(bytes, std::align_val_t{kChunkAlignment}); }

void free_chunk(void* p, size_t) noexcept { ::operator delete(p, std::align_val_t{kChunkAlignment}); }

#endif

}  // namespace binfuse::fusion::detail
