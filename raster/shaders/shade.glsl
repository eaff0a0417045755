// The local lighting of `radiosity render`'s techniques (docs/render.md), shared by
// lit_vertex.vert (per vertex, Gouraud) and lit_pixel.frag (per pixel, Phong shading). Needs
// `pc` (LitPush) and `lights`.
const float kPi = 3.14159265358979;

// The irradiance light `s` delivers at p on a surface facing it, and the unit direction l to it.
vec3 incident(ViewLight s, vec3 p, out vec3 l) {
  if (s.position.w == RAD_LIGHT_DIRECTIONAL) {
    l = -s.direction.xyz;
    return s.intensity.rgb;
  }
  vec3 d = s.position.xyz - p;
  float r2 = max(dot(d, d), 1e-30);
  l = d * inversesqrt(r2);
  float f = 1.0 / r2;
  float c = dot(s.direction.xyz, -l);  // cos between the light's axis and the way to p
  if (s.position.w == RAD_LIGHT_SPOT) f *= smoothstep(s.direction.w, s.intensity.w, c);
  if (s.position.w == RAD_LIGHT_LOBE) f *= max(c, 0.0);
  return s.intensity.rgb * f;
}

// Outgoing radiance at p (normal n, unit) toward the eye, of a material with reflectance rho,
// specular ks and Phong exponent shininess, emitting Le, whose solution shows radiance Lr.
vec3 shade(vec3 p, vec3 n, vec3 rho, vec3 ks, float shininess, vec3 Le, vec3 Lr) {
  uint f = pc.flags.x;
  if ((f & RAD_SHADE_COLOUR) != 0u) return rho;
  vec3 L = vec3(0.0);
  if ((f & RAD_SHADE_RADIOSITY) != 0u) L += Lr;
  if ((f & RAD_SHADE_AMBIENT) != 0u) L += Le + rho * pc.ambient.rgb;
  if ((f & (RAD_SHADE_DIFFUSE | RAD_SHADE_SPECULAR)) == 0u) return L;
  vec3 v = normalize(pc.view.eye.xyz - p);
  // Normalized Phong: (shininess + 2) / (2 pi) makes the lobe reflect at most ks of E.
  float norm = (shininess + 2.0) / (2.0 * kPi);
  for (uint i = 0u; i < pc.flags.y; ++i) {
    vec3 l;
    vec3 E = incident(lights[i], p, l);
    float nl = dot(n, l);
    if (nl <= 0.0) continue;
    E *= nl;
    if ((f & RAD_SHADE_DIFFUSE) != 0u) L += rho / kPi * E;
    if ((f & RAD_SHADE_SPECULAR) != 0u) {
      float rv = max(dot(reflect(-l, n), v), 0.0);
      L += ks * norm * (shininess > 0.0 ? pow(rv, shininess) : 1.0) * E;
    }
  }
  return L;
}
