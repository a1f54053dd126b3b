// rrr/model/compute_threads: LibTorch's and OpenBLAS's thread pools, set together.
#include "rrr/model/compute_threads.h"

#include <dlfcn.h>

#include <algorithm>
#include <thread>

#include <ATen/Parallel.h>

namespace rrr {

ComputeThreads SetComputeThreads(int intra_op, int blas_threads) {
  ComputeThreads used;
  used.intra_op = intra_op > 0 ? intra_op : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(used.intra_op);
  // Looked up at run time: the BLAS is whatever libblas.so.3 the system's alternatives select.
  using SetThreadsFn = void (*)(int);
  if (auto* set_blas = reinterpret_cast<SetThreadsFn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    used.blas = blas_threads > 0 ? blas_threads : 1;
    set_blas(used.blas);
  }
  return used;
}

}  // namespace rrr
