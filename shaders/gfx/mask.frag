#version 450
#extension GL_GOOGLE_include_directive : require
// The mask-only draw: the curly quads with the brush's alpha mask and the quad's colour, no
// relief and no light, behind the same opaque cores as the painting. It is the cheapest textured
// brush there is, so painting / this is what the paper's bump mapping costs on this driver.
// Takes stroke.vert's outputs, as stroke.frag does.
#include "stroke_interface.glsl"
#include "brush.glsl"

layout(location = 0) in vec2 inSV;
layout(location = 1) flat in vec4 inColour;
layout(location = 2) flat in vec4 inFrame;
layout(location = 3) flat in uint inLayer;
layout(location = 4) flat in vec4 inUnusedLight;  // stroke.vert's light vectors, not needed here
layout(location = 0) out vec4 outColour;

void main() {
    vec3 uvw = vec3(brushU(inSV.x, inFrame.z, inFrame.w), inSV.y, float(inLayer));
    float alpha = textureLod(brushes, uvw, 0.0).r * inColour.a;
    if (alpha <= 0.0) discard;
    outColour = vec4(inColour.rgb, alpha);
}
