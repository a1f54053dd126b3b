// tests/common/torch_test_threads: every test program that uses LibTorch starts with one intra-op
// thread and OpenBLAS at one thread (rrr/model/compute_threads.h), whatever the LibTorch's default.
//
// ctest runs two programs at once on the two cores. LibTorch 1.13 (Debian 12) starts with one
// thread; 2.x starts with one per core, and with OpenBLAS's own pool beside it two concurrent
// programs spin against each other: the suite ran 5-13x slower per test on LibTorch 2.6 until this
// was added. Tests that want more threads set them themselves (the parity tests do).
#include "rrr/core/process_memory.h"
#include "rrr/model/compute_threads.h"

namespace {

// And, as the rrr program does, freed memory stays in the process (rrr/core/process_memory.h).
const bool kOneThread = (rrr::RetainFreedMemory(), rrr::SetComputeThreads(1), true);

}  // namespace
