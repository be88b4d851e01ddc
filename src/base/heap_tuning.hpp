// For programs, not called by the library: keep freed blocks in the heap for the next frame.
//
// A video's per-frame buffers are large (at 1024x768 the impressionist style's 200k strokes, their mesh
// and its 1.4 M edges are ~70 MB) and come and go every frame. glibc serves blocks that large with mmap
// and unmaps them on free, so each frame would fault its memory in again page by page: on a 2-core
// machine about half the time of the impressionist bookkeeping, a quarter of a curly frame's. From the heap, never trimmed below 512 MB, a freed block serves the next frame; the
// resident size stays at the peak, which a painting run reaches on its first frames anyway. The impasto
// command and the bench tools call this first; an engine on glibc may do the same (README).
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace impasto {

inline void keepFreedBlocksInHeap() {
#if defined(__GLIBC__)
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
}

}  // namespace impasto
