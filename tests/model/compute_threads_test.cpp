// tests/model/compute_threads_test: SetComputeThreads sets LibTorch's intra-op pool and, when the
// process's BLAS is OpenBLAS, OpenBLAS's own pool (to 1 by default: the two pools spinning at two
// threads each on two cores made a training step twice as slow, rrr/model/compute_threads.h).
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <ATen/Parallel.h>

#include "rrr/model/compute_threads.h"

namespace rrr {
namespace {

int OpenBlasThreads() {
  using GetThreadsFn = int (*)();
  auto* get = reinterpret_cast<GetThreadsFn>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  return get ? get() : -1;
}

TEST(ComputeThreads, SetsLibTorchAndOpenBlasPools) {
  const int before = at::get_num_threads();
  ComputeThreads used = SetComputeThreads(2);
  EXPECT_EQ(used.intra_op, 2);
  EXPECT_EQ(at::get_num_threads(), 2);
  EXPECT_EQ(used.blas, OpenBlasThreads() == -1 ? -1 : 1);
  if (used.blas != -1) {
    EXPECT_EQ(OpenBlasThreads(), 1);
  }

  used = SetComputeThreads(1, 2);
  EXPECT_EQ(at::get_num_threads(), 1);
  if (used.blas != -1) {
    EXPECT_EQ(used.blas, 2);
    EXPECT_EQ(OpenBlasThreads(), 2);
  }

  used = SetComputeThreads(0);  // one per core
  EXPECT_GE(used.intra_op, 1);
  EXPECT_EQ(at::get_num_threads(), used.intra_op);
  SetComputeThreads(before);
}

}  // namespace
}  // namespace rrr
