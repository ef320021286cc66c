// Process-wide tuning, in one place: memory and vision both decode camera
// frames, and each used to set glibc's malloc thresholds itself, with
// different values (whichever ran last won).
#pragma once

namespace scadas {

// Keeps frame-sized buffers in the heap instead of mapping them per call.
// Process-wide and idempotent: the first call sets it.
void KeepFrameBuffersInTheHeap();

}  // namespace scadas
