// rrr/model/compute_threads: one call that sets how many CPU threads tensor work uses.
//
// LibTorch runs element-wise and reduction ops on its OpenMP pool, and matrix products in the
// system BLAS. Debian's fast BLAS (libopenblas0-pthread) keeps its own pthread pool; after each
// product its workers spin, and so do OpenMP's after each parallel region, so with both pools at
// two threads on two cores they take turns stealing each other's cores (measured on the 2-core
// machine, tiny training config: 0.526 s per step with both pools at 2 threads, 0.277 s with
// OpenBLAS at 1 and LibTorch at 2, 0.257 s with both at 1). SetComputeThreads therefore sets
// LibTorch's pool and gives OpenBLAS's pool `blas_threads` (1 unless told otherwise).
#pragma once

namespace rrr {

struct ComputeThreads {
  int intra_op = 1;  // LibTorch intra-op threads used
  int blas = -1;     // OpenBLAS threads set; -1 when the BLAS in use is not OpenBLAS
};

// intra_op <= 0 means one per online core. blas_threads <= 0 means 1. When the process's BLAS is
// not OpenBLAS (no openblas_set_num_threads symbol), only LibTorch's pool is set.
ComputeThreads SetComputeThreads(int intra_op, int blas_threads = 1);

}  // namespace rrr
