#version 450
#extension GL_GOOGLE_include_directive : require
// A straight stroke of a given radius with a 1-px linear alpha falloff (Litwinowicz 1997 §3.A), or
// a textured brush over the rectangle around the line (Color Plates 7-8).
#include "stroke_interface.glsl"
#include "brush.glsl"

layout(location = 0) in vec4 inLocal;  // straight_stroke.vert says what it holds for each brush
layout(location = 1) flat in vec4 inColour;
layout(location = 0) out vec4 outColour;

// Every stroke of a draw has the same brush (stroke_renderer.cpp), so the choice is made when the
// pipeline is made: a CPU driver runs both sides of a branch on an input for every fragment, and
// the antialiased line would pay for the texture fetch it never uses.
layout(constant_id = 1) const bool kTextured = false;
// The atlas holds colour textures (the artist's RGBA brushes); without them no stroke looks for one.
layout(constant_id = 2) const bool kColourBrushes = false;

void main() {
    vec3 colour = inColour.rgb;
    float alpha;
    if (!kTextured) {
        // Distance to the line drawn slightly past its clipped ends: along it from its middle.
        float along = max(abs(inLocal.x) - inLocal.z, 0.0);
        alpha = clamp(inLocal.w - length(vec2(along, inLocal.y)), 0.0, 1.0);
    } else {
        vec3 uvw = inLocal.xyz;
        if (uvw.x < 0.0 || uvw.x > 1.0 || uvw.y < 0.0 || uvw.y > 1.0) discard;
        if (kColourBrushes && inLocal.w > 0.5) {
            // An RGBA brush texture: its colour multiplies the stroke colour (Color Plates 7-8).
            vec4 texel = textureLod(brushes, vec3(uvw.xy, inLocal.w - 1.0), 0.0);
            alpha = texel.a;
            colour *= texel.rgb;
        } else {
            vec2 texel = textureLod(brushes, uvw, 0.0).rg;
            alpha = texel.r;
            colour *= 0.8 + 0.4 * texel.g;  // the brush's grey texture multiplies the stroke colour
        }
    }
    alpha *= inColour.a;
    if (alpha <= 0.0) discard;
    outColour = vec4(kWide ? max(colour, 0.0) : clamp(colour, 0.0, 1.0), alpha);
}
