// Layouts shared by the C++ host code and the cluster-culling kernel (cull_clusters.comp).
#ifndef RAD_CULL_LAYOUT_H
#define RAD_CULL_LAYOUT_H

#include "formfactor/hemicube_layout.h"  // a view is a FaceProjection

#ifdef __cplusplus
#include <cstdint>
#include <glm/vec4.hpp>
namespace rad::gpu {
using uint = uint32_t;
using vec4 = glm::vec4;
#endif

// cull_clusters.comp: one workgroup per view scans that view's clusters in order, CULL_GROUP
// at a time. cull_clusters_serial.comp (CPU devices): one invocation per view, CULL_SERIAL_GROUP
// views a workgroup (lavapipe's SIMD width here: one vector of lanes).
#define CULL_GROUP 128
#define CULL_SERIAL_GROUP 8

// A run of consecutive triangles of a non-indexed vertex buffer and its bounding box, and,
// where its triangles belong to one closed solid (cull_kernel.h's ClusterSolids), their normal
// cone: a face skips the cluster where the eye lies behind every triangle's plane and outside
// the solid's box.
struct CullCluster {
  vec4 boxMin;    // xyz; w: the cone's plane offset (the least n.(v - apex) of its triangles)
  vec4 boxMax;    // xyz; w: the cone's radius (the farthest vertex from apex)
  vec4 cone;      // xyz: the axis (unit); w: cos of the half-angle, CULL_NO_CONE where none
  vec4 apex;      // xyz: where the plane offsets are measured from; w: sin of the half-angle
  vec4 solidMin;  // the solid's box (xyz), where there is a cone
  vec4 solidMax;
  // The normals of the cluster's own triangles, for occlusion culling (cull_tests.glsl's
  // grazed), measured from the box's centre: xyz the axis (unit), w cos of the half-angle,
  // CULL_NO_CONE where a triangle is a sliver or the cone opens wider than about 75 degrees.
  vec4 planes;
  vec4 planeSpan;  // x: the least, y: the greatest n.(v - centre) of its triangles; z: sin of the half-angle; w: the farthest vertex
  uint firstVertex;
  uint vertexCount;
  uint pad0;
  uint pad1;
};
#define CULL_NO_CONE 2.0

// VkDrawIndirectCommand.
struct DrawCommand {
  uint vertexCount;
  uint instanceCount;
  uint firstVertex;
  uint firstInstance;
};

// Occlusion culling (cull_tests.glsl's occluded): per set of views that share an eye (a
// hemicube's five faces), up to CULL_MAX_OCCLUDERS convex planar polygons drawn opaque and
// front-facing, each as its plane and the planes through the eye and its edges, all relative to
// the views' eye (FaceProjection.eyeNear), with unit normals.
#define CULL_MAX_OCCLUDERS 8
#define CULL_OCCLUDER_EDGES 8
struct CullOccluder {
  vec4 plane;  // xyz: the front normal n; w: the eye's height over the plane (n.(p - eye) + w: p's height)
  vec4 edge[CULL_OCCLUDER_EDGES];  // xyz: the outward normal m of the plane through the eye and edge k
  uint edges;
  uint pad0;
  uint pad1;
  uint pad2;
};
struct CullOccluderSet {
  uint count;       // occluders in use
  float edgeSlack;  // a box must lie inside each edge plane by this x its distance (rasterizer snapping)
  uint pad0;
  uint pad1;
  CullOccluder occluders[CULL_MAX_OCCLUDERS];
};

struct CullPush {
  uint clusterFirst;  // this list's clusters: clusters[clusterFirst, clusterFirst + clusterCount)
  uint clusterCount;
  uint commandBase;   // the list's commands start at word commandBase, view v's v * clusterCount commands on
  uint countBase;     // view v's command count goes to counts[countBase + v]
  uint statsIndex;    // counts[statsIndex] += triangles kept, over all views
  uint firstView;     // view v (its workgroup or invocation) culls views[firstView + v], drawn as instance firstView + v
  uint commandStatsIndex;  // counts[commandStatsIndex] += commands written, over all views
  uint commandWords;  // 4: DrawCommand; 5: VkDrawIndexedIndirectCommand (an indexed list's)
  uint views;         // views culled (cull_clusters_serial.comp: invocations [0, views))
  uint occluderViews;  // views per occluder set: view v tests set v / occluderViews; 0: no occlusion culling
  uint occludedStatsIndex;  // counts[occludedStatsIndex] += clusters dropped by an occluder, over all views
};

#ifdef __cplusplus
}  // namespace rad::gpu
#endif
#endif
