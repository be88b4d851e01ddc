// Which quad and which of its corners a vertex is. Every quad of a draw comes from one
// non-instanced triangle list, six vertices a quad: a CPU driver shades vertices eight at a time
// over the whole list, where an instance of four vertices would be a pass of its own.
#ifndef IMPASTO_QUAD_CORNER_GLSL
#define IMPASTO_QUAD_CORNER_GLSL

// The quad's index in the quad buffer.
int quadIndex() { return gl_VertexIndex >> 2; }

// Its corner: 0 = (p0, left), 1 = (p0, right), 2 = (p1, left), 3 = (p1, right). Triangles (0, 1, 2)
// and (2, 1, 3), the order a triangle strip over the four corners gives.
uint quadCorner() { return uint(gl_VertexIndex) & 3u; }

#endif
