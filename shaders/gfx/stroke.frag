#version 450
#extension GL_GOOGLE_include_directive : require
// Bump-mapped brush stroke: alpha mask, normal from the height map, a directional light (diffuse +
// specular) in brush space, alpha-blended over what is below.
#include "stroke_interface.glsl"
#include "brush.glsl"

layout(location = 0) in vec2 inSV;
layout(location = 1) flat in vec4 inColour;
layout(location = 2) flat in vec4 inFrame;
layout(location = 3) flat in uint inLayer;  // of the brush atlas, with the quad's relief level
layout(location = 4) flat in vec4 inLight;  // light.xy, halfway.xy in brush space (stroke.vert)
layout(location = 0) out vec4 outColour;

// The shininess when it is a whole number in [0, 63], else -1 (set at pipeline creation,
// stroke_renderer.cpp). pow() costs a CPU driver a log and an exp per fragment; with the exponent
// known, the squarings below unroll and fold to a few multiplies (x^24: five).
layout(constant_id = 0) const int kWholeShininess = -1;
// The atlas holds colour textures after every brush's relief layers (the artist's RGBA brushes, the
// others white): each brush's multiplies its strokes' colour. kBrushCount: the brushes in the atlas.
layout(constant_id = 2) const bool kColourBrushes = false;
layout(constant_id = 3) const int kBrushCount = 1;

float specularPower(float x) {
    if (kWholeShininess < 0) return pow(x, pc.shading.z);
    float result = 1.0, square = x;
    for (int bit = 0; bit < 6; ++bit) {
        if (((kWholeShininess >> bit) & 1) != 0) result *= square;
        square *= square;
    }
    return result;
}

void main() {
    // The mask is at full resolution in every layer: the planner's coverage guarantee counts on its
    // opaque core, which minified mip levels would blur into the soft sides. The layer's relief is at
    // the quad's level (stroke.vert).
    vec4 texel = textureLod(brushes, vec3(brushU(inSV.x, inFrame.z, inFrame.w), inSV.y, float(inLayer)), 0.0);
    float alpha = texel.r * inColour.a;
    if (alpha <= 0.0) discard;

    // The normal n = normalize(vec3(slope, 1)) in brush space, dotted with the light and the halfway
    // vector (stroke.vert turns their x, y into brush space; their z is the same in every frame)
    // without forming n: one reciprocal square root serves both.
    vec2 slope = bumpSlope(texel.ba, pc.light.w);
    float norm = inversesqrt(dot(slope, slope) + 1.0);
    float nl = (dot(slope, inLight.xy) + pc.light.z) * norm;
    float nh = (dot(slope, inLight.zw) + pc.halfway.z) * norm;
    float diffuse = 1.0 + pc.shading.x * (max(nl, 0.0) - pc.light.z);
    float specular = pc.shading.y * max(specularPower(max(nh, 0.0)) - pc.halfway.w, 0.0);
    vec3 colour = inColour.rgb;
    if (kColourBrushes) {
        float colourLayer = float(uint(kBrushCount * kReliefLevels) + inLayer / uint(kReliefLevels));
        colour *= textureLod(brushes, vec3(brushU(inSV.x, inFrame.z, inFrame.w), inSV.y, colourLayer), 0.0).rgb;
    }
    if (kWide) {
        // Relative to the stroke's colour: on paint brighter than white (a frame's highlight) the
        // relief's light grows with it, so the ridges show as they do on white, and nothing is clamped.
        float bright = max(1.0, max(colour.r, max(colour.g, colour.b)));
        outColour = vec4(max(colour * diffuse + specular * bright, 0.0), alpha);
    } else {
        // The 8-bit target clamps to [0, 1] on its own.
        outColour = vec4(colour * diffuse + specular, alpha);
    }
}
