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
  // The scene index the first material taken from the .mtl gets (ObjMesh::materials are
  // appended to the scene's materials): the scene's material count.
  uint32_t firstNewMaterial = 0;
};

struct ObjMesh {
  std::vector<Facet> facets;  // transformed, with planLength set uniformly
  std::vector<std::string> warnings;
  // Materials made from the .mtl (Kd -> reflectance, Ke -> emission) for usemtl names that
  // byName does not map, named "FILE:NAME"; facets refer to them from firstNewMaterial on.
  std::vector<Material> materials;
  std::vector<std::string> inputFiles;  // the .mtl files read
};

// A .mtl file's materials by newmtl name: Kd as reflectance (components of 1 or more taken as
// 0.99, with a warning: a reflectance is below 1), Ke as emission (radiant exitance, as the
// scene's "emission"); other keys are ignored. Errors (InputError) name `sceneFile` and
// `where` (the JSON path and the file), warnings `where`.
std::map<std::string, Material> parseMtl(const std::string& text, const std::string& sceneFile,
                                         const std::string& where, std::vector<std::string>& warnings);

// Reads `path` (already resolved against the scene's directory) and the .mtl files its mtllib
// lines name (beside it). A face takes the scene material mesh.materials maps its usemtl name
// to; else, when a .mtl defines the name, a material made from it; else the surface's.
ObjMesh importObj(const std::string& path, const ObjImport& options);
// The same for OBJ text in memory, with the .mtl materials given.
ObjMesh importObjText(const std::string& text, const ObjImport& options,
                      const std::map<std::string, Material>& mtl = {});

}  // namespace rad
