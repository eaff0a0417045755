# Floor 2: the one place that owns Vulkan, and the form-factor compute kernels.
add_library(rad_compute STATIC
  context.cpp
  resources.cpp
  unique.cpp
  ff_kernels.cpp
  cull_kernel.cpp
  pipeline_cache.cpp
)
target_include_directories(rad_compute PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rad_compute PUBLIC rad_solver Vulkan::Vulkan)
radiosity_embed_shaders(TARGET rad_compute
  SOURCES shaders/ff_accumulate.comp shaders/ff_compact.comp
          shaders/ff_accumulate_float.comp shaders/ff_compact_float.comp shaders/ff_compact_samples.comp
          shaders/ff_accumulate_pixels.comp shaders/cull_clusters.comp shaders/cull_clusters_serial.comp
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/ff_layout.h ${CMAKE_CURRENT_SOURCE_DIR}/shaders/cull_layout.h
          ${CMAKE_CURRENT_SOURCE_DIR}/shaders/cull_tests.glsl
          ${PROJECT_SOURCE_DIR}/solver/formfactor/hemicube_layout.h
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/shaders ${PROJECT_SOURCE_DIR}/solver)
