// The heap's allocator settings and its huge pages (heap.hpp).
#include "curesim/common/heap.hpp"

#include <malloc.h>
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>

namespace curesim::common {
namespace {

constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
// Below M_MMAP_THRESHOLD, so that glibc takes it from the heap (brk).
constexpr std::size_t kHugeHeapBytes = std::size_t{30} << 20;

// Grows the heap by kHugeHeapBytes and marks its whole 2 MiB ranges for huge pages; the block
// is then freed into the heap's top, and a spacer holds the part before the first huge page, so
// that the next allocations come from huge pages.
void BackHeapWithHugePages() {
  auto* const block = static_cast<char*>(std::malloc(kHugeHeapBytes));
  if (block == nullptr) return;
  const auto address = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t begin = (address + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  const std::uintptr_t end = (address + kHugeHeapBytes) & ~(kHugePageBytes - 1);
  std::free(block);
  if (end <= begin || madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE) != 0) {
    return;
  }
  // glibc's chunk for a request of r bytes is r + 8 rounded up to 16: a request of gap - 8 takes
  // the top's first gap bytes, so the top starts at `begin`. Never freed (untouched but its
  // first page); if glibc placed it elsewhere it is of no use and given back.
  const std::size_t gap = begin - address;
  if (gap < 64) return;
  void* const spacer = std::malloc(gap - 8);
  if (spacer != block) std::free(spacer);
}

}  // namespace

void SetUpHeap() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  BackHeapWithHugePages();
}

}  // namespace curesim::common
