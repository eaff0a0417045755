// The hemicube vertex shaders' projection (hemicube.vert, hemicube_skirt.vert,
// hemicube_patch.vert): instance i draws face i % 5 of shooter i / 5 into layer i, with the
// viewport its face's draws set (hemicube_mesh.h's ViewGroup): R x R for the top face,
// R x R/2 for the upper half of a side face. Needs raster_layout.h and
// GL_ARB_shader_viewport_layer_array.
layout(set = 0, binding = 0, std430) readonly buffer Faces { FaceProjection faces[]; };

// Projects `position` onto this instance's face and picks its layer; returns the face.
FaceProjection placeOnFace(vec3 position) {
  FaceProjection f = faces[gl_InstanceIndex];
  vec3 q = position - f.eyeNear.xyz;  // eye-relative first, so large coordinates keep precision
  gl_Position = vec4(dot(q, f.x.xyz), dot(q, f.y.xyz), f.eyeNear.w, dot(q, f.w.xyz));
  gl_Layer = gl_InstanceIndex;
  return f;
}
