// One batch of hemicubes rendered on the test device with their item buffers kept, for the
// tests that compare item buffers pixel for pixel between draw paths.
#pragma once
#include <cstdint>
#include <vector>

#include "hemicube_source.h"
#include "mesh/geometry.h"
#include "raster/raster_device.h"

struct RenderedItems {
  std::vector<uint32_t> items;  // lastItems(): every hemicube of the one batch
  std::vector<rad::SparseRow> rows;
  rad::Counters counters;
  bool culled = false;
  uint32_t clusters = 0;    // triangleClusters()
  uint32_t patchDraws = 0;  // patches drawn whole
};

inline RenderedItems renderItems(const rad::Geometry& geo, rad::HemicubeOptions ho,
                                 const std::vector<rad::ShooterRequest>& req) {
  ho.keepItems = true;
  ho.batch = uint32_t(req.size());  // one computeRows call, one batch: lastItems() holds all
  rad::HemicubeSource source(device(), geo, ho);
  RenderedItems out;
  out.rows.resize(req.size());
  source.computeRows(req, out.rows);
  out.items = source.lastItems();
  out.counters = source.counters();
  out.culled = source.culling();
  out.clusters = source.triangleClusters();
  out.patchDraws = source.patchDraws();
  return out;
}
