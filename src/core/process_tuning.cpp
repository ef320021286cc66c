#include "scadas/core/process_tuning.hpp"

#include <malloc.h>

namespace scadas {

// A turn decodes a camera frame (700 kB at 640x360) to describe it and to
// analyse it. Left to glibc, a buffer that size is mapped from the kernel and
// handed back on every call (or the heap top trimmed), and on this VM those
// page faults cost more than the decoding: 2 ms instead of 0.5 (docs/memory.md,
// the memory bench). Kept in the heap, it is reused. The thresholds are well
// above any frame buffer either module asks for.
void KeepFrameBuffersInTheHeap() {
  static const bool once = [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    return true;
  }();
  (void)once;
}

}  // namespace scadas
