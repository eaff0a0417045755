// Wavefront OBJ meshes as surfaces (tinyobjloader): faces become planar convex facets.
// Problems with the file are InputErrors located at the scene's "mesh/file" key; problems the
// bake can live with (degenerate faces, non-manifold edges) are warnings.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "scene/scene.h"

namespace rad {

struct ObjImport {
  std::string sceneFile;  // for messages
  std::string jsonPath;   // the "file" key, e.g. "/surfaces/3/mesh/file"
  std::string shownName;  // the file as the scene names it
  uint32_t material = 0;  // faces whose OBJ material is not in byName
  std::map<std::string, uint32_t> byName;  // OBJ material name (usemtl) -> scene material
  glm::dmat4 transform{1.0};
};

struct ObjMesh {
  std::vector<Facet> facets;  // transformed, with planLength set uniformly
  std::vector<std::string> warnings;
};

// Reads `path` (already resolved against the scene's directory). The .mtl file is never read:
// faces are matched to scene materials by their usemtl names.
ObjMesh importObj(const std::string& path, const ObjImport& options);
// The same for OBJ text in memory.
ObjMesh importObjText(const std::string& text, const ObjImport& options);

}  // namespace rad
