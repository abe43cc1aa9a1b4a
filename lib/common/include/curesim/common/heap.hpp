#pragma once
// The heap of a curesim process: glibc's allocator set for runs whose buffers are allocated and
// freed over and over (docs/notes/performance-history.md), on transparent huge pages.

namespace curesim::common {

// Call first thing in main, before the run allocates. Blocks up to 32 MiB come from the heap,
// and freed memory is kept up to 64 MiB: by default glibc maps each block over 128 KiB (HDF5's
// filter buffers, a chunk each) apart and unmaps it when freed, so that every such block's pages
// fault in again. And the heap is grown once by 30 MiB (virtual until touched), its whole 2 MiB
// ranges marked for transparent huge pages (madvise MADV_HUGEPAGE), so that what the process
// allocates next faults in 2 MiB at a time: a page fault costs about 10 us on the development
// VM, a huge page about 130 us for its 512 pages. Where THP is off, 4 KiB pages as before.
void SetUpHeap();

}  // namespace curesim::common
