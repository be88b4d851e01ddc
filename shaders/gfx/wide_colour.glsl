// The quads' colours at full depth, one per quad (impasto::QuadBatch::wideColours: RGB in 0..1, above 1
// where the frame holds more than white), read where kWide is set instead of the packed 8-bit colour.
#ifndef IMPASTO_WIDE_COLOUR_GLSL
#define IMPASTO_WIDE_COLOUR_GLSL

layout(std430, binding = 3) readonly buffer WideColours { vec4 wideColours[]; };

#endif
