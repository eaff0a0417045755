#version 460
#extension GL_GOOGLE_include_directive : require
// Per-view cluster culling: workgroup v tests every cluster's box against view v's frustum
// (and a closed solid's cluster's normal cone against its eye: backFacing) and writes the
// clusters it may see, in cluster order, as draw commands with firstInstance = v, then their number. The order is the vertex buffer's whatever the device
// schedules, so the item buffers are those of drawing every triangle: a cluster is dropped
// only when all eight corners of its box lie outside one plane of the frustum, where none of
// its triangles can cover a pixel centre.
#include "cull_layout.h"

layout(local_size_x = CULL_GROUP) in;

layout(set = 0, binding = 0, std430) readonly buffer Views { FaceProjection views[]; };
layout(set = 0, binding = 1, std430) readonly buffer Clusters { CullCluster clusters[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Commands { DrawCommand commands[]; };
layout(set = 0, binding = 3, std430) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push { CullPush pc; };

shared uint scan[CULL_GROUP];

// Outside by more than a relative 2^-16: float rounding of the box corners and of the dot
// products (~2^-23 relative) can never drop a cluster that reaches into the view.
const float kSlack = 1.0 / 65536.0;

bool mayBeSeen(FaceProjection v, CullCluster c) {
  uint inside = 0u;  // bit k: some corner is not outside plane k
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
  uint view = gl_WorkGroupID.x;
  FaceProjection v = views[pc.firstView + view];
  uint base = pc.commandBase + view * pc.clusterCount;
  uint kept = 0u;       // commands written so far, the same in every invocation
  uint triangles = 0u;  // this invocation's kept triangles
  for (uint first = 0u; first < pc.clusterCount; first += CULL_GROUP) {
    uint i = first + gl_LocalInvocationID.x;
    bool keep = i < pc.clusterCount && mayBeSeen(v, clusters[pc.clusterFirst + i]) &&
                !backFacing(v, clusters[pc.clusterFirst + i]);
    // Inclusive prefix sum of the keep flags (Hillis-Steele in shared memory).
    scan[gl_LocalInvocationID.x] = keep ? 1u : 0u;
    barrier();
    for (uint d = 1u; d < CULL_GROUP; d <<= 1u) {
      uint add = gl_LocalInvocationID.x >= d ? scan[gl_LocalInvocationID.x - d] : 0u;
      barrier();
      scan[gl_LocalInvocationID.x] += add;
      barrier();
    }
    if (keep) {
      CullCluster c = clusters[pc.clusterFirst + i];
      commands[base + kept + scan[gl_LocalInvocationID.x] - 1u] =
          DrawCommand(c.vertexCount, 1u, c.firstVertex, pc.firstView + view);
      triangles += c.vertexCount / 3u;
    }
    kept += scan[CULL_GROUP - 1];
    barrier();  // everyone has read scan[] before the next chunk overwrites it
  }
  if (gl_LocalInvocationID.x == 0u) counts[pc.countBase + view] = kept;
  if (triangles > 0u) atomicAdd(counts[pc.statsIndex], triangles);
}
