#version 450
// The raw draw of straight strokes: flat.frag, taking in what straight_stroke.vert writes.
layout(location = 0) in vec4 inUnused0;
layout(location = 1) flat in vec4 inUnused1;
layout(location = 0) out vec4 outColour;

void main() { outColour = vec4(1.0, 0.0, 1.0, 1.0); }
