#version 460
#extension GL_GOOGLE_include_directive : require
// Per-view cluster culling: invocation v tests every cluster's box against view v's frustum
// (and a closed solid's cluster's normal cone against its eye: backFacing) and writes the
// clusters it may see, in cluster order, as draw commands with firstInstance = v, then their
// number. Kept clusters that follow each other (the clusters tile the vertex buffer) are one
// command, unless one may be clipped (mayClip): lavapipe pays microseconds per command on its
// one draw thread. The order is the vertex buffer's whatever the device schedules, so the
// item buffers are those of drawing every triangle: a cluster is dropped only when all eight
// corners of its box lie outside one plane of the frustum, where none of its triangles can
// cover a pixel centre.
// One invocation per view walks the view's clusters in order (a scene's hemicube has about a
// hundred): no shared memory and no barriers, which lavapipe runs as coroutine switches of
// every SIMD group of the workgroup (measured: a workgroup of 128 per view with a shared-memory
// scan took 50 us a view on this machine).
#include "cull_layout.h"

layout(local_size_x = CULL_GROUP) in;

layout(set = 0, binding = 0, std430) readonly buffer Views { FaceProjection views[]; };
layout(set = 0, binding = 1, std430) readonly buffer Clusters { CullCluster clusters[]; };
// VkDrawIndirectCommand or, for an indexed list, VkDrawIndexedIndirectCommand: pc.commandWords
// words each, the count first, then the instance count, the first vertex (index), the vertex
// offset (indexed: 0) and the first instance last.
layout(set = 0, binding = 2, std430) writeonly buffer Commands { uint commands[]; };
layout(set = 0, binding = 3, std430) buffer Counts { uint counts[]; };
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

void main() {
  const uint view = gl_GlobalInvocationID.x;
  if (view >= pc.views) return;
  FaceProjection v = views[pc.firstView + view];
  const uint base = pc.commandBase + view * pc.clusterCount * pc.commandWords;  // this view's commands
  uint kept = 0u;       // commands begun
  bool open = false;    // the last cluster was kept: its run is open
  bool joins = false;   // and a run may go on from it
  uint runFirst = 0u;   // the open run's first vertex
  uint triangles = 0u;  // kept triangles
  for (uint i = 0u; i < pc.clusterCount; ++i) {
    CullCluster c = clusters[pc.clusterFirst + i];
    bool mayClip = false;
    const bool keep = mayBeSeen(v, c, mayClip) && !backFacing(v, c);
    const bool continues = keep && !mayClip && joins;
    if (open && !continues) {  // the run through cluster i - 1 ends there
      CullCluster last = clusters[pc.clusterFirst + i - 1u];
      commands[base + (kept - 1u) * pc.commandWords] = last.firstVertex + last.vertexCount - runFirst;
    }
    if (keep && !continues) {
      const uint k = base + kept * pc.commandWords;
      commands[k + 1u] = 1u;
      commands[k + 2u] = c.firstVertex;
      if (pc.commandWords == 5u) commands[k + 3u] = 0u;
      commands[k + pc.commandWords - 1u] = pc.firstView + view;
      runFirst = c.firstVertex;
      ++kept;
    }
    if (keep) triangles += c.vertexCount / 3u;
    open = keep;
    joins = keep && !mayClip;
  }
  if (open) {  // a run through the list's last cluster
    CullCluster last = clusters[pc.clusterFirst + pc.clusterCount - 1u];
    commands[base + (kept - 1u) * pc.commandWords] = last.firstVertex + last.vertexCount - runFirst;
  }
  counts[pc.countBase + view] = kept;
  if (kept > 0u) atomicAdd(counts[pc.commandStatsIndex], kept);
  if (triangles > 0u) atomicAdd(counts[pc.statsIndex], triangles);
}
