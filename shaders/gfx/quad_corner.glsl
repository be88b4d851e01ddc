// Which quad and which of its corners a vertex is. The quads are drawn as instances of
// kQuadsPerInstance quads each, from an index buffer of four vertices and two triangles a quad
// (StrokeRenderer::uploadQuadIndices), not one quad an instance: a CPU driver takes each instance
// through its vertex pipeline on its own, and shades, sets up and bins the quads of a large one with
// much less work than those of many small ones, whose four vertices fill half its SIMD lanes.
#ifndef IMPASTO_QUAD_CORNER_GLSL
#define IMPASTO_QUAD_CORNER_GLSL

#include "gpu/shader_constants.h"

// The quad's index in the quad buffer (the draw's vertex offset is four times its first quad).
int quadIndex() { return (gl_VertexIndex >> 2) + gl_InstanceIndex * kQuadsPerInstance; }

// Its corner: 0 = (p0, left), 1 = (p0, right), 2 = (p1, left), 3 = (p1, right).
uint quadCorner() { return uint(gl_VertexIndex) & 3u; }

#endif
