// What both cluster-culling kernels share (cull_clusters.comp, a workgroup per view, and
// cull_clusters_serial.comp, an invocation per view): the bindings and the tests of a cluster
// against a view. The kernel's contract (in cluster order, runs merged, a cluster dropped only
// where none of its triangles can cover a pixel centre) is cull_clusters.comp's comment.
#ifndef RAD_CULL_TESTS_GLSL
#define RAD_CULL_TESTS_GLSL
#include "cull_layout.h"

layout(set = 0, binding = 0, std430) readonly buffer Views { FaceProjection views[]; };
layout(set = 0, binding = 1, std430) readonly buffer Clusters { CullCluster clusters[]; };
// VkDrawIndirectCommand or, for an indexed list, VkDrawIndexedIndirectCommand: pc.commandWords
// words each, the count first, then the instance count, the first vertex (index), the vertex
// offset (indexed: 0) and the first instance last.
layout(set = 0, binding = 2, std430) writeonly buffer Commands { uint commands[]; };
layout(set = 0, binding = 3, std430) buffer Counts { uint counts[]; };
layout(set = 0, binding = 4, std430) readonly buffer Occluders { CullOccluderSet occluderSets[]; };
layout(push_constant) uniform Push { CullPush pc; };

// Outside by more than a relative 2^-16: float rounding of the box corners and of the dot
// products (~2^-23 relative) can never drop a cluster that reaches into the view.
const float kSlack = 1.0 / 65536.0;

// Where lavapipe may clip some triangle of the cluster: a corner nearer than twice the near
// plane or outside the frustum sideways (its draw module clips at the viewport: it has no
// guard band; measured: merging clusters out to 4 x the frustum cost more than it saved). A
// draw with one clipped vertex sends its whole segment of up to 1024 vertices through the
// draw module's per-triangle pipeline, so such a cluster is drawn alone, not merged into a run.
bool mayBeSeen(FaceProjection v, CullCluster c, out bool mayClip) {
  uint inside = 0u;  // bit k: some corner is not outside plane k
  mayClip = false;
  for (int k = 0; k < 8; ++k) {
    vec3 p = vec3((k & 1) != 0 ? c.boxMax.x : c.boxMin.x, (k & 2) != 0 ? c.boxMax.y : c.boxMin.y,
                  (k & 4) != 0 ? c.boxMax.z : c.boxMin.z);
    vec3 q = p - v.eyeNear.xyz;
    float x = dot(q, v.x.xyz), y = dot(q, v.y.xyz), w = dot(q, v.w.xyz);
    float slack = kSlack * (abs(x) + abs(y) + abs(w) + v.eyeNear.w);
    if (x <= w + slack) inside |= 1u;
    if (-x <= w + slack) inside |= 2u;
    if (y <= w + slack) inside |= 4u;
    if (-y <= w + slack) inside |= 8u;
    if (w >= v.eyeNear.w - slack) inside |= 16u;
    mayClip = mayClip || w < 2.0 * v.eyeNear.w || max(abs(x), abs(y)) > w;
  }
  return inside == 31u;
}

// Back-face culling of a closed solid's cluster (cull_kernel.h's ClusterSolids), where the
// eye sees the solid from outside. A ray from an eye outside the solid that meets one of its
// back faces has entered it through a front face nearer along the ray (the solid is watertight
// in the vertex buffer's floats, so its rasterized front faces cover every pixel its back faces
// do), and hemicube.frag pushes back faces behind front faces at equal depth: such a back face
// never wins a pixel, and dropping it changes none. Three conditions keep that true as drawn:
// - Outside: the eye lies outside the solid's box by more than twice the near distance. A point
//   of a face's frustum (|q.X|, |q.Y| <= q.F in the face's orthonormal frame, hemicube.h) that
//   the near plane clips (q.F < near) lies within sqrt(3) near of the eye, so no front face is
//   clipped away in front of a back face.
// - Off the silhouette: the cone covers the cluster's triangles and those sharing a vertex
//   with them (makeClusters), so none of them meets a front face. Along a silhouette edge
//   the back face's interpolated depth can beat the front face's by rounding where the two
//   nearly coincide (measured on lavapipe: a box's top, seen at 8 degrees from below, won a
//   pixel of the side in front of it).
// - Not grazing: every plane has the eye behind it by more than kGrazing of the distance
//   (about 3.6 degrees), so no culled triangle is a sliver on screen, tested on the cone with
//   slack for the float rounding of the eye, the cone and these products.
const float kGrazing = 1.0 / 16.0;

bool backFacing(FaceProjection v, CullCluster c) {
  if (c.cone.w > 1.0) return false;
  vec3 e = v.eyeNear.xyz;
  float m = 2.0 * v.eyeNear.w + kSlack * (dot(abs(e), vec3(1.0)) + dot(abs(c.solidMax.xyz - c.solidMin.xyz), vec3(1.0)));
  if (all(greaterThanEqual(e, c.solidMin.xyz - m)) && all(lessThanEqual(e, c.solidMax.xyz + m))) return false;
  vec3 u = e - c.apex.xyz;
  float lhs = c.cone.w * dot(c.cone.xyz, u) + c.apex.w * length(cross(c.cone.xyz, u));
  float slack = kGrazing * (length(u) + c.boxMax.w) + kSlack * (dot(abs(e), vec3(1.0)) + dot(abs(c.apex.xyz), vec3(1.0)));
  return lhs + slack < c.boxMin.w;
}

// Occlusion culling, tested last, on clusters the tests above keep: a cluster is dropped where
// its whole box lies inside one occluder's shadow pyramid, behind the occluder's plane and inside
// every plane through the eye and one of its edges, each with slack. The host (raster/'s
// occluders.h) picks occluders that are convex planar polygons whose triangles tile them
// watertight in the vertex buffer's floats, front-facing to the eye, whose plane has the eye in
// front of it by at least twice the near distance (no point of it is clipped by a face's near
// plane) and by 1/64 of the distance (not seen edge-on), and a cluster counts only where none of
// its triangles is seen edge-on (grazed). Then every pixel centre the cluster could cover has a ray that crosses the occluder
// inside its edges by edgeSlack (a quarter pixel at the face's finest, far more than the
// rasterizer's snapping of either's vertices), so an occluder triangle covers it, nearer by at
// least kBehind of the depth (more than hemicube.frag's back-face push): the cluster never wins
// that pixel, and since the winner of a pixel is never behind another fragment, dropping it
// changes no pixel. The box is tested by its support along each normal: centre and half size,
// its distance from the eye bounded by |centre - eye| + |half size|.
const float kBehind = 1.0 / 1024.0;

// Where a cluster may hold a triangle that the eye sees nearly edge-on (its plane passing within
// kEdgeOn of the distance of the eye, about 0.9 degrees): rasterized, such a sliver's depth is a
// plane fitted to vertices a fraction of a pixel apart, and rounding can put its fragments
// anywhere in depth
// (measured on lavapipe: the top of a shelf at the eye's height, three rooms away, won a pixel
// through two walls). Its cluster is drawn, as the rasterizer would have it. Tested on the
// cluster's normal cone (CullCluster::planes): the eye in front of every triangle's plane or
// behind every one by the margin, the cone's bounds on n.u taken only on the side of the axis
// where they hold. Measured on scale_300k's shipped mesh: of the triangles the occluders could
// hide, this keeps about half (the floors and walls of the other rooms lie in the planes of this
// room's, so an eye on them sees those edge-on); 1/1024 instead keeps about as many.
const float kEdgeOn = 1.0 / 64.0;

bool grazed(vec3 eye, CullCluster c) {
  if (c.planes.w > 1.0) return true;
  const vec3 centre = 0.5 * (c.boxMin.xyz + c.boxMax.xyz);
  const vec3 u = eye - centre;
  const float along = c.planes.w * dot(c.planes.xyz, u), across = c.planeSpan.z * length(cross(c.planes.xyz, u));
  const float slack = kEdgeOn * (length(u) + c.planeSpan.w) +
                      kSlack * (dot(abs(eye), vec3(1.0)) + dot(abs(centre), vec3(1.0)) + c.planeSpan.w);
  if (along > 0.0 && along - across - c.planeSpan.y > slack) return false;  // in front of every plane
  return !(along < 0.0 && along + across - c.planeSpan.x < -slack);         // behind every one
}

bool occluded(uint set, CullCluster c, vec3 eye, uint count, float edgeSlack) {
  const vec3 h = 0.5 * (c.boxMax.xyz - c.boxMin.xyz);
  const vec3 q = 0.5 * (c.boxMax.xyz + c.boxMin.xyz) - eye;
  const float reach = length(q) + length(h);  // at least any corner's distance from the eye
  const float rounding = kSlack * (dot(abs(eye), vec3(1.0)) + dot(abs(c.boxMax.xyz) + abs(c.boxMin.xyz), vec3(1.0)));
  if (grazed(eye, c)) return false;
  for (uint k = 0u; k < count; ++k) {
    const vec4 plane = occluderSets[set].occluders[k].plane;
    if (dot(plane.xyz, q) + dot(abs(plane.xyz), h) + plane.w + kBehind * reach + rounding >= 0.0) continue;
    const uint edges = occluderSets[set].occluders[k].edges;
    bool inside = true;
    for (uint j = 0u; j < edges && inside; ++j) {
      const vec3 m = occluderSets[set].occluders[k].edge[j].xyz;
      inside = dot(m, q) + dot(abs(m), h) + edgeSlack * reach + rounding < 0.0;
    }
    if (inside) return true;
  }
  return false;
}

#endif
