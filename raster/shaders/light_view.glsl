// A light's view (raster/light_source.h) as a FaceProjection: a cube face around a point or spot
// light is hemicube.vert's perspective (w.w = 0); w.w > 0 marks a directional light's
// orthographic view, depth falling linearly from 1 at the eye to 0.5 at 1 / w.w along w, so
// nearer stays greater (reverse-Z) and hemicube.frag's back-face push keeps its meaning.
vec4 lightClip(FaceProjection f, vec3 position) {
  vec3 q = position - f.eyeNear.xyz;  // eye-relative first, so large coordinates keep precision
  float d = dot(q, f.w.xyz);
  if (f.w.w > 0.0) return vec4(dot(q, f.x.xyz), dot(q, f.y.xyz), 1.0 - 0.5 * d * f.w.w, 1.0);
  return vec4(dot(q, f.x.xyz), dot(q, f.y.xyz), f.eyeNear.w, d);
}
