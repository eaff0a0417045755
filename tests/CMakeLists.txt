# One GoogleTest binary per floor, each registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

set(RADIOSITY_SCENES_DIR ${PROJECT_SOURCE_DIR}/scenes)

function(radiosity_test_binary name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    RADIOSITY_SCENES_DIR="${RADIOSITY_SCENES_DIR}"
    RADIOSITY_BINARY="$<TARGET_FILE:radiosity>")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

radiosity_test_binary(solver_tests solver rad_solver)
radiosity_test_binary(compute_tests compute rad_compute rad_solver)
radiosity_test_binary(raster_tests raster rad_raster rad_compute rad_solver)
radiosity_test_binary(app_tests app rad_solver)
add_dependencies(app_tests radiosity)
