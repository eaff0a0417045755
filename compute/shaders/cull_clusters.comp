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
// cover a pixel centre, or inside an occluder's shadow (cull_tests.glsl's occluded), where none
// can win one.
#include "cull_tests.glsl"

layout(local_size_x = CULL_GROUP) in;

shared uint keeps[CULL_GROUP];     // per invocation: its cluster is kept
shared uint scan[CULL_GROUP];      // run starts up to each invocation, inclusive
shared uint runFirst[CULL_GROUP];  // first vertex of each run begun in this chunk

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
  uint occludedClusters = 0u;
  const uint set = pc.occluderViews > 0u ? (pc.firstView + view) / pc.occluderViews : 0u;
  const uint occluders = pc.occluderViews > 0u ? occluderSets[set].count : 0u;
  const float edgeSlack = occluders > 0u ? occluderSets[set].edgeSlack : 0.0;
  for (uint first = 0u; first < pc.clusterCount; first += CULL_GROUP) {
    uint i = first + lane;
    uint state = kDropped;
    bool mayClip = false;
    if (i < pc.clusterCount && mayBeSeen(v, clusters[pc.clusterFirst + i], mayClip) &&
        !backFacing(v, clusters[pc.clusterFirst + i])) {
      if (occluders > 0u && occluded(set, clusters[pc.clusterFirst + i], v.eyeNear.xyz, occluders, edgeSlack))
        ++occludedClusters;
      else
        state = mayClip ? kAlone : kJoins;
    }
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
  if (occludedClusters > 0u) atomicAdd(counts[pc.occludedStatsIndex], occludedClusters);
}
