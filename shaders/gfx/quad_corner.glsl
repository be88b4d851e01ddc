// Which quad and which of its corners a vertex is. The quads are drawn from an index buffer, four
// vertices and two triangles a quad (StrokeRenderer::uploadQuadIndices), not as instances: a CPU
// driver shades the vertices of many quads at once, and sets up and bins each quad's triangles with
// less work, where an instance of four vertices is a pass of its own through its vertex pipeline.
#ifndef IMPASTO_QUAD_CORNER_GLSL
#define IMPASTO_QUAD_CORNER_GLSL

// The quad's index in the quad buffer.
int quadIndex() { return gl_VertexIndex >> 2; }

// Its corner: 0 = (p0, left), 1 = (p0, right), 2 = (p1, left), 3 = (p1, right).
uint quadCorner() { return uint(gl_VertexIndex) & 3u; }

#endif
