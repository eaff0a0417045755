#version 460
#extension GL_GOOGLE_include_directive : require
// cull_clusters.comp for CPU devices (lavapipe), the same draw commands word for word: one
// invocation per view walks the view's clusters in order (a scene's hemicube has about a
// hundred), with no shared memory and no barriers, which lavapipe runs as coroutine switches
// of every SIMD group of the workgroup (measured on this machine's Cornell box: 0.09 CPU-s of
// the kernel against 0.2, about 1 us a view against 20 in lavapipe's compute threads). A GPU
// keeps the workgroup per view: there, a long list walked by one invocation would be slow.
#include "cull_tests.glsl"

layout(local_size_x = CULL_SERIAL_GROUP) in;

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
  uint occludedClusters = 0u;
  const uint set = pc.occluderViews > 0u ? (pc.firstView + view) / pc.occluderViews : 0u;
  const uint occluders = pc.occluderViews > 0u ? occluderSets[set].count : 0u;
  const float edgeSlack = occluders > 0u ? occluderSets[set].edgeSlack : 0.0;
  for (uint i = 0u; i < pc.clusterCount; ++i) {
    CullCluster c = clusters[pc.clusterFirst + i];
    bool mayClip = false;
    bool keep = mayBeSeen(v, c, mayClip) && !backFacing(v, c);
    if (keep && occluders > 0u && occluded(set, c, v.eyeNear.xyz, occluders, edgeSlack)) {
      keep = false;
      ++occludedClusters;
    }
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
  if (occludedClusters > 0u) atomicAdd(counts[pc.occludedStatsIndex], occludedClusters);
}
