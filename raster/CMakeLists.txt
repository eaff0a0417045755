# Floor 3: graphics pipelines on compute/'s device: hemicube item buffers and camera views.
add_library(rad_raster STATIC
  hemicube_source.cpp
  hemicube_mesh.cpp
  patch_draw.cpp
  closed_solids.cpp
  occluders.cpp
  batch_plan.cpp
  skirts.cpp
  camera_view.cpp
  light_source.cpp
)
target_include_directories(rad_raster PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rad_raster PUBLIC rad_compute)
radiosity_embed_shaders(TARGET rad_raster
  SOURCES shaders/hemicube.vert shaders/hemicube_skirt.vert shaders/hemicube.frag
          shaders/hemicube_patch.vert shaders/hemicube_patch.frag shaders/view.vert shaders/view.frag
          shaders/lit_vertex.vert shaders/lit_pixel.vert shaders/lit_pixel.frag
          shaders/light.vert shaders/light_skirt.vert
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/raster_layout.h ${CMAKE_CURRENT_SOURCE_DIR}/shaders/shade.glsl
          ${CMAKE_CURRENT_SOURCE_DIR}/shaders/lit_inputs.glsl
          ${CMAKE_CURRENT_SOURCE_DIR}/shaders/hemicube_face.glsl ${CMAKE_CURRENT_SOURCE_DIR}/shaders/hemicube_item.glsl
          ${CMAKE_CURRENT_SOURCE_DIR}/shaders/light_view.glsl ${PROJECT_SOURCE_DIR}/solver/formfactor/hemicube_layout.h
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/shaders ${PROJECT_SOURCE_DIR}/solver)
