// Process-wide allocator settings for vibiso's executables.
//
// Eigen's matrix products allocate their packing buffers on the heap when they exceed its stack
// limit (128 kB), once per product. glibc serves blocks above its mmap threshold (128 kB at
// start) with a fresh mmap and returns them with munmap, so a block-wise loop of products (the
// streamed ARX Gram matrix, Welch segments) page-faults its buffers in again on every block:
// measured 2.1 s instead of 0.5 s for the order-20, 6 x 6, 1e5-sample ARX fit on this machine.
// Raising the mmap and trim thresholds keeps such blocks in the heap and reuses them, and a
// large top pad grows the heap in big steps instead of one brk (and its page faults) per block.
#pragma once

namespace vibiso {

// Blocks up to 32 MB come from the heap, the heap grows 64 MB at a time, and up to 512 MB of
// freed heap is kept for reuse.
// Call once at the start of main(). A no-op where the C library has no mallopt.
void TuneAllocatorForLargeBlocks();

}  // namespace vibiso
