#version 460
// Backs of one-sided polygons are black: they emit and reflect nothing.
layout(location = 0) in vec3 vRadiance;
layout(location = 0) out vec4 outColor;

void main() { outColor = gl_FrontFacing ? vec4(vRadiance, 1.0) : vec4(0.0, 0.0, 0.0, 1.0); }
