# Floor 1: the scene model, meshing, sparse rows, progressive shooting, Embree, writers.
# No Vulkan header is included here.
add_library(rad_solver STATIC
  scene.cpp
  hemicube.cpp
  geometry.cpp
  progressive.cpp
  output.cpp
)
target_include_directories(rad_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rad_solver
  PUBLIC nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE OpenEXR::OpenEXR PNG::PNG)
