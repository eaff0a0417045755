// What lit_vertex.vert and lit_pixel.vert read: the lit vertex (camera_view.h's LitView), the
// push constants, the local lights; and where a vertex lands in clip space (as view.vert).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 radiance;
layout(location = 3) in vec3 reflectance;
layout(location = 4) in vec3 specular;
layout(location = 5) in float shininess;
layout(location = 6) in vec3 emission;  // radiance the material emits, E / pi

layout(push_constant) uniform Push { LitPush pc; };
layout(std430, set = 0, binding = 0) readonly buffer Lights { ViewLight lights[]; };

#include "shade.glsl"

vec4 clipPosition() {
  vec3 q = position - pc.view.eye.xyz;
  return vec4(dot(q, pc.view.x.xyz), dot(q, pc.view.y.xyz), pc.view.eye.w, dot(q, pc.view.w.xyz));
}
