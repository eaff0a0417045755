#version 460
#extension GL_GOOGLE_include_directive : require
// Per-view cluster culling: workgroup v tests every cluster's box against view v's frustum
// (and a closed solid's cluster's normal cone against its eye: backFacing) and writes the
// clusters it may see, in cluster order, as draw commands with firstInstance = v, then their
// number. Kept clusters that follow each other (the clusters tile the vertex buffer) are one
// command, unless one may be clipped (mayClip): lavapipe pays microseconds per command on its
// one draw thread. The order is the vertex buffer's whatever the device schedules, so the
// item buffers are those of drawing every triangle: a cluster is dropped only when all eight
// corners of its box lie outside one plane of the frustum, where none of its triangles can
// cover a pixel centre.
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

shared uint keeps[CULL_GROUP];     // per invocation: its cluster is kept
shared uint scan[CULL_GROUP];      // run starts up to each invocation, inclusive
shared uint runFirst[CULL_GROUP];  // first vertex of each run begun in this chunk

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

// Writes the vertex count of the run that ends before cluster `next`: command base + s - 1,
// begun at runFirst[s - 1] in this chunk or, where s = 0, at openFirst in a chunk before.
void closeRun(uint base, uint s, uint openFirst, uint next) {
  CullCluster last = clusters[pc.clusterFirst + next - 1u];
  uint from = s > 0u ? runFirst[s - 1u] : openFirst;
  commands[pc.commandBase + (base + s - 1u) * pc.commandWords] = last.firstVertex + last.vertexCount - from;
}

const uint kDropped = 0u, kJoins = 1u, kAlone = 2u;  // keeps[]

void main() {
  const uint lane = gl_LocalInvocationID.x;
  const uint view = gl_WorkGroupID.x;
  FaceProjection v = views[pc.firstView + view];
  uint base = view * pc.clusterCount;  // this view's commands, counted in commands
  // The same in every invocation: commands begun so far, what the chunk before ended with
  // (a kept cluster: its run still open; one that a run may go on from) and where that run began.
  uint kept = 0u;
  bool open = false, openJoins = false;
  uint openFirst = 0u;
  uint triangles = 0u;  // this invocation's kept triangles
  for (uint first = 0u; first < pc.clusterCount; first += CULL_GROUP) {
    uint i = first + lane;
    uint state = kDropped;
    bool mayClip = false;
    if (i < pc.clusterCount && mayBeSeen(v, clusters[pc.clusterFirst + i], mayClip) &&
        !backFacing(v, clusters[pc.clusterFirst + i]))
      state = mayClip ? kAlone : kJoins;
    keeps[lane] = state;
    barrier();
    bool keep = state != kDropped;
    bool prevKept = lane > 0u ? keeps[lane - 1u] != kDropped : open;  // cluster i - 1's run is open
    bool prevJoins = lane > 0u ? keeps[lane - 1u] == kJoins : openJoins;
    bool continues = state == kJoins && prevJoins;
    bool begins = keep && !continues;
    // Inclusive prefix sum of the run starts (Hillis-Steele in shared memory).
    scan[lane] = begins ? 1u : 0u;
    barrier();
    for (uint d = 1u; d < CULL_GROUP; d <<= 1u) {
      uint add = lane >= d ? scan[lane - d] : 0u;
      barrier();
      scan[lane] += add;
      barrier();
    }
    if (keep) triangles += clusters[pc.clusterFirst + i].vertexCount / 3u;
    if (begins) {
      CullCluster c = clusters[pc.clusterFirst + i];
      uint k = pc.commandBase + (base + kept + scan[lane] - 1u) * pc.commandWords;
      runFirst[scan[lane] - 1u] = c.firstVertex;
      // A run's vertexCount is written by the invocation that closes it (below), never here,
      // so no word of a command has two writers.
      commands[k + 1u] = 1u;
      commands[k + 2u] = c.firstVertex;
      if (pc.commandWords == 5u) commands[k + 3u] = 0u;
      commands[k + pc.commandWords - 1u] = pc.firstView + view;
    }
    barrier();
    // Cluster i closes the run that ends at cluster i - 1 (i may be one past the last).
    if (prevKept && !continues && i <= pc.clusterCount)
      closeRun(base + kept, scan[lane] - (begins ? 1u : 0u), openFirst, i);
    uint begun = scan[CULL_GROUP - 1u];
    if (begun > 0u) openFirst = runFirst[begun - 1u];
    open = keeps[CULL_GROUP - 1u] != kDropped;
    openJoins = keeps[CULL_GROUP - 1u] == kJoins;
    kept += begun;
    barrier();  // everyone has read keeps[], scan[] and runFirst[] before the next chunk writes them
  }
  // A run through the list's last cluster, where the clusters fill the last chunk.
  if (open && lane == 0u) closeRun(base + kept, 0u, openFirst, pc.clusterCount);
  if (lane == 0u) {
    counts[pc.countBase + view] = kept;
    atomicAdd(counts[pc.commandStatsIndex], kept);
  }
  if (triangles > 0u) atomicAdd(counts[pc.statsIndex], triangles);
}
