// rrr/core/process_memory: glibc malloc settings that keep freed memory in the process.
#include "rrr/core/process_memory.h"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rrr {

RetainedMemory RetainFreedMemory() {
  RetainedMemory result;
#if defined(__GLIBC__)
  // No block gets its own mapping (the main arena grows with brk, and glibc still falls back to
  // mmap if brk cannot grow); freed memory at the top of the heap is never trimmed. Both are what
  // GLIBC_TUNABLES=glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=... would set.
  const bool no_mmap = mallopt(M_MMAP_MAX, 0) == 1;
  const bool no_trim = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;  // int-sized; 1 GiB of free top kept
  result.applied = no_mmap && no_trim;
#endif
  return result;
}

}  // namespace rrr
