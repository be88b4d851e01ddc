#version 450
#extension GL_GOOGLE_include_directive : require
// A straight stroke of a given radius with a 1-px linear alpha falloff (Litwinowicz 1997 §3.A), or
// a textured brush over the rectangle around the line (Color Plates 7-8) when a brush is named.
#include "stroke_interface.glsl"
#include "brush.glsl"

layout(location = 0) in vec2 inLocal;
layout(location = 1) flat in vec4 inColour;
layout(location = 2) flat in vec4 inShape;
layout(location = 3) flat in uint inBrush;
layout(location = 0) out vec4 outColour;

void main() {
    float len = inShape.x, radius = inShape.y, extend = inShape.z;
    vec3 colour = inColour.rgb;
    float alpha;
    if (inBrush == kAntialiased) {
        // Distance to the line drawn slightly past its clipped ends.
        float along = max(max(-extend - inLocal.x, inLocal.x - (len + extend)), 0.0);
        float dist = length(vec2(along, inLocal.y));
        alpha = clamp(radius + 0.5 - dist, 0.0, 1.0);
    } else {
        float full = len + 2.0 * (radius + extend);
        vec3 uvw = vec3((inLocal.x + radius + extend) / full, inLocal.y / (2.0 * radius) + 0.5, float(inBrush));
        if (uvw.x < 0.0 || uvw.x > 1.0 || uvw.y < 0.0 || uvw.y > 1.0) discard;
        vec2 texel = textureLod(brushes, uvw, 0.0).rg;
        alpha = texel.r;
        colour *= 0.8 + 0.4 * texel.g;  // the brush's grey texture multiplies the stroke colour
    }
    alpha *= inColour.a;
    if (alpha <= 0.0) discard;
    outColour = vec4(clamp(colour, 0.0, 1.0), alpha);
}
