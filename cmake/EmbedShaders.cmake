# radiosity_embed_shaders(TARGET <lib> SOURCES a.comp b.vert ... DEPENDS shared.h ...)
# Compiles each GLSL file to SPIR-V with glslangValidator at build time and embeds it as a
# uint32_t array in a generated header <name>_<stage>.spv.h (symbol k_<name>_<stage>), so the
# program never looks for shader files at run time. DEPENDS lists headers the shaders include,
# so that a change to a shared layout rebuilds both the C++ and GLSL sides.
function(radiosity_embed_shaders)
  cmake_parse_arguments(ARG "" "TARGET" "SOURCES;DEPENDS;INCLUDE_DIRS" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
  file(MAKE_DIRECTORY ${out_dir})
  set(include_flags)
  foreach(dir ${ARG_INCLUDE_DIRS})
    list(APPEND include_flags -I${dir})
  endforeach()
  set(headers)
  foreach(src ${ARG_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    get_filename_component(ext ${src} EXT)
    string(SUBSTRING ${ext} 1 -1 stage)
    set(symbol k_${name}_${stage})
    set(header ${out_dir}/${name}_${stage}.spv.h)
    add_custom_command(
      OUTPUT ${header}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 ${include_flags}
              --vn ${symbol} -o ${header} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src} ${ARG_DEPENDS}
      COMMENT "glslangValidator ${src}"
      VERBATIM)
    list(APPEND headers ${header})
  endforeach()
  target_sources(${ARG_TARGET} PRIVATE ${headers})
  target_include_directories(${ARG_TARGET} PRIVATE ${out_dir})
endfunction()
