# Floor 1: the scene model, meshing, sparse rows, progressive shooting, Embree, writers.
# No Vulkan header is included here.
file(GLOB RAD_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rad_solver STATIC ${RAD_SOLVER_SOURCES})
target_include_directories(rad_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rad_solver
  PUBLIC nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE OpenEXR::OpenEXR PNG::PNG embree tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF)
