// rrr/core/process_memory: keeps the memory a process frees for its next allocations.
//
// glibc serves every block above its mmap threshold (128 KiB, growing to at most 32 MiB) with a
// fresh mmap and unmaps it on free, and trims the top of the heap back to the kernel. A network
// forward allocates and frees the same large temporaries (attention scores, MLP activations, DPT
// feature maps) on every layer and frame, so every one of them is faulted in again page by page
// (measured on the 2-core machine, r3_large 504x378 streaming step: 27 % of all CPU time in page
// faults, 4.3 M faults per run). RetainFreedMemory tells glibc's allocator to take even large
// blocks from the heap and not to give freed memory back, so a freed block is reused warm. The
// process's resident memory then stays at its high-water mark, which is what a long run reaches
// anyway. Programs call it first thing in main(); a library user decides for their own process.
#pragma once

namespace rrr {

struct RetainedMemory {
  bool applied = false;  // false when the C library is not glibc (nothing was changed)
};

// Idempotent. Call before the first large allocation.
RetainedMemory RetainFreedMemory();

}  // namespace rrr
