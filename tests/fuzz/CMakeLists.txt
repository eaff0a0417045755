# The scene parser and validator under libFuzzer, AddressSanitizer and UBSan: a project of its
# own so it builds with clang and without Vulkan or Embree (only what scene loading needs).
#   CC=clang CXX=clang++ cmake -S tests/fuzz -B build-fuzz -G Ninja && ninja -C build-fuzz
#   ./build-fuzz/scene_fuzz -max_total_time=60 -max_len=4096 -dict=tests/fuzz/scene.dict \
#       build-fuzz/corpus tests/fuzz/corpus
# (new inputs go to the first directory, so the seed corpus in the tree stays as it is).
# Needs Debian's clang and libclang-rt-14-dev (the fuzzer and sanitizer runtimes).
cmake_minimum_required(VERSION 3.22)
project(radiosity_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (libFuzzer): CC=clang CXX=clang++ cmake -S tests/fuzz ...")
endif()
find_package(nlohmann_json REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(glm REQUIRED)

set(SOLVER ${CMAKE_CURRENT_SOURCE_DIR}/../../solver)
# Scene loading and what it needs: OBJ import and primitives (scene.cpp), meshing and the
# pre-bake diagnostics (called on every valid scene).
add_executable(scene_fuzz scene_fuzz.cpp
  ${SOLVER}/scene/scene.cpp ${SOLVER}/scene/obj_import.cpp ${SOLVER}/scene/shapes.cpp ${SOLVER}/mesh/geometry.cpp
  ${SOLVER}/mesh/diagnostics.cpp ${SOLVER}/base/input_file.cpp ${SOLVER}/scene/lights.cpp)
target_include_directories(scene_fuzz PRIVATE ${SOLVER})
# scene.h declares `const std::vector<Override>& overrides = {}` with nlohmann/json_fwd.hpp
# only; clang (unlike gcc) instantiates the vector there and needs the complete json type.
target_compile_options(scene_fuzz PRIVATE -include nlohmann/json.hpp)
set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_compile_options(scene_fuzz PRIVATE ${FUZZ_FLAGS} -fno-omit-frame-pointer -g -O1)
target_link_options(scene_fuzz PRIVATE ${FUZZ_FLAGS})
target_link_libraries(scene_fuzz PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader glm::glm)
