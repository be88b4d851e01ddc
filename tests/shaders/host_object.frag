#version 450
// Lambert plus a little Blinn-Phong specular, in a saturated orange-red, so the painted object is easy
// to find by its hue.
layout(location = 0) in vec3 worldPosition;
layout(location = 1) in vec3 worldNormal;
layout(location = 0) out vec4 outColour;

const vec3 kAlbedo = vec3(1.0, 0.22, 0.04);
const vec3 kToLight = normalize(vec3(-0.45, 0.75, 0.6));  // up-left, towards the viewer (+Y is up)
const float kAmbient = 0.3;
const float kSpecular = 0.22;
const float kShininess = 24.0;

void main() {
    vec3 n = normalize(worldNormal);
    vec3 v = normalize(-worldPosition);
    vec3 h = normalize(kToLight + v);
    float diffuse = max(dot(n, kToLight), 0.0);
    float specular = diffuse > 0.0 ? pow(max(dot(n, h), 0.0), kShininess) : 0.0;
    vec3 c = kAlbedo * (kAmbient + (1.0 - kAmbient) * diffuse) + vec3(kSpecular * specular);
    outColour = vec4(min(c, vec3(1.0)), 1.0);
}
