#version 450
// The raw draw: the same quads as the real stroke pass, but one flat colour per
// fragment, no texture and no lighting, so the time it takes is what the driver charges for the
// geometry alone. Opaque, so the canvas shows the quads' exact footprint; blending stays on in the
// pipeline (as in the real pass) so the comparison is fair. Matches StrokeRenderer::kRawColour.

// Declared, unused: stroke.vert writes these five (flat_straight.frag takes straight_stroke.vert's),
// and validation warns of every vertex output the fragment shader does not take in. The driver
// drops them as dead.
layout(location = 0) in vec2 inUnused0;
layout(location = 1) flat in vec4 inUnused1;
layout(location = 2) flat in vec4 inUnused2;
layout(location = 3) flat in uint inUnused3;
layout(location = 4) flat in vec4 inUnused4;
layout(location = 0) out vec4 outColour;

void main() { outColour = vec4(1.0, 0.0, 1.0, 1.0); }
