#version 450
#extension GL_GOOGLE_include_directive : require
// Bump-mapped brush stroke: alpha mask, normal from the height map, a directional light (diffuse +
// specular) in brush space (the vertex shader turned the light into it), alpha-blended over what is below.
#include "stroke_interface.glsl"
#include "brush.glsl"

layout(location = 0) in vec2 inUV;
layout(location = 1) flat in vec4 inColour;
layout(location = 2) flat in vec4 inLight;
layout(location = 3) flat in uint inBrush;
layout(location = 0) out vec4 outColour;

void main() {
    vec3 uvw = vec3(inUV, float(inBrush & 0xFFFFu));
    // The mask is read at full resolution: the planner's coverage guarantee counts on its opaque core,
    // which minified mip levels would blur into the soft sides.
    float alpha = textureLod(brushes, uvw, 0.0).r * inColour.a;
    if (alpha <= 0.0) discard;

    vec3 n = bumpNormal(uvw, float(inBrush >> 16), pc.light.w);
    // Shading relative to a flat canvas, so a stroke keeps its colour on average and only its
    // relief catches the light.
    float diffuse = 1.0 + pc.shading.x * (max(dot(n, vec3(inLight.xy, pc.light.z)), 0.0) - pc.light.z);
    float specular = pc.shading.y * max(pow(max(dot(n, vec3(inLight.zw, pc.halfway.z)), 0.0), pc.shading.z) - pc.halfway.w, 0.0);
    outColour = vec4(clamp(inColour.rgb * diffuse + specular, 0.0, 1.0), alpha);
}
