// Process-wide malloc tuning the scene memory asks for, private to memory/.
// Kept apart so it is easy to find: process tuning belongs to the
// application, and is to move there (issue 17, "one place for process
// tuning").
#pragma once

namespace scadas::memory {

// Keeps frame-sized buffers in the heap instead of mapping them per call.
// Process-wide, set once by the first call (the first SceneMemory::Open()).
void KeepFrameBuffersInTheHeap();

}  // namespace scadas::memory
