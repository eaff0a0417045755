// Embree's view of a Geometry: one triangle mesh of the same triangles the rasterizer draws,
// Embree primitive id = triangle index, mapped to elements through Geometry::triangleElement.
// It answers two questions in batches: is a segment blocked (shadow rays of the ray-cast form
// factors) and which element does a ray see first (the visibility audit of the raster path).
// No Embree header leaks out of here: the device and scene are held behind a pointer.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <glm/vec3.hpp>

#include "mesh/geometry.h"

namespace rad {

// A ray in world coordinates, from origin along dir (any length; t is measured in units of
// |dir|) over t in (0, tfar].
struct WorldRay {
  glm::dvec3 origin{0.0};
  glm::dvec3 dir{0.0, 0.0, 1.0};
  double tfar = 0.0;
};

// How a batch is handed to Embree: one call per ray, 16-wide packets, or one stream call.
// Packet16 is the default: it measured fastest for both shadow rays and audit rays (README).
enum class RayBatching { Single, Packet16, Stream };

class EmbreeScene {
 public:
  // Builds the BVH (robust, high quality). Throws RuntimeError when Embree fails.
  explicit EmbreeScene(const Geometry& geometry);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // blocked[k] = 1 when some triangle, front or back, lies on ray k within (0, tfar].
  void occluded(std::span<const WorldRay> rays, std::span<uint8_t> blocked,
                RayBatching batching = RayBatching::Packet16) const;
  // element[k]: the element whose triangle ray k hits first within (0, tfar], or kNoElement
  // when it hits nothing or the back of a triangle (polygons are one-sided: a back face
  // occludes but shows no element). distance (optional) gets the hit's t, or +inf.
  void firstHit(std::span<const WorldRay> rays, std::span<uint32_t> element,
                RayBatching batching = RayBatching::Packet16, std::span<float> distance = {}) const;
  uint32_t firstHit(const glm::dvec3& origin, const glm::dvec3& dir) const;

  // How far ray origins are pushed off a surface along its normal, and how far short of a
  // target surface shadow rays stop: relative to the scene's size, so a scene scaled by 1e-3
  // or 1e4 gives the same answer.
  double offset() const { return offset_; }
  static constexpr double kRelativeOffset = 1e-5;  // x the scene diagonal

  const Geometry& geometry() const { return geo_; }

 private:
  struct Impl;
  // Throws RuntimeError with the error the callback recorded, if any, naming `during`.
  void check(const char* during) const;

  const Geometry& geo_;
  std::unique_ptr<Impl> impl_;
  double offset_ = 0.0;
};

}  // namespace rad
