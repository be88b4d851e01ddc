#version 450
// The host engine's test object (tests/post_process_test.cpp): a lit cube, drawn over the video frame
// before Impasto paints the composed image. World space = view space: the camera sits at the origin
// looking down -Z.
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;

layout(push_constant) uniform Push {
    mat4 mvp;    // projection * model
    mat4 model;  // rotation and translation (no scale), so mat3(model) turns normals
} pc;

layout(location = 0) out vec3 worldPosition;
layout(location = 1) out vec3 worldNormal;

void main() {
    vec4 world = pc.model * vec4(inPosition, 1.0);
    worldPosition = world.xyz;
    worldNormal = mat3(pc.model) * inNormal;
    gl_Position = pc.mvp * vec4(inPosition, 1.0);
}
