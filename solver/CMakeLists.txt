# Floor 1: the solver core, one static library per sub-folder, in the order the data flows:
#   base/ -> scene/ -> mesh/ -> formfactor/ -> solve/, and output/ beside solve/.
# Includes are folder-qualified ("scene/scene.h") from this directory. No Vulkan header is
# included anywhere here; tests/floors_check.py (CTest `floors`) checks which folder includes
# which, and each library links only the ones below it, so a wrong dependency also fails to link.
function(rad_solver_library name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

rad_solver_library(rad_base base)
configure_file(base/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/base/version.h @ONLY)
target_include_directories(rad_base PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rad_base PUBLIC Threads::Threads)

rad_solver_library(rad_scene scene)
target_link_libraries(rad_scene PUBLIC rad_base nlohmann_json::nlohmann_json
  PRIVATE tinyobjloader::tinyobjloader)

rad_solver_library(rad_mesh mesh)
target_link_libraries(rad_mesh PUBLIC rad_scene)

rad_solver_library(rad_formfactor formfactor)
target_link_libraries(rad_formfactor PUBLIC rad_mesh PRIVATE embree)

rad_solver_library(rad_solve solve)
target_link_libraries(rad_solve PUBLIC rad_formfactor)

rad_solver_library(rad_output output)
target_link_libraries(rad_output PUBLIC rad_mesh
  PRIVATE OpenEXR::OpenEXR PNG::PNG TinyGLTF::TinyGLTF)

# The reference path tracer and image comparison: beside solve/, independent of it.
rad_solver_library(rad_reference reference)
target_link_libraries(rad_reference PUBLIC rad_formfactor rad_output PRIVATE embree)

# Everything of floor 1, for the floors above and the tests.
add_library(rad_solver INTERFACE)
target_link_libraries(rad_solver INTERFACE rad_scene rad_mesh rad_formfactor rad_solve rad_output rad_reference)
