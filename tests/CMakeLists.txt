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
radiosity_test_binary(app_tests app rad_solver rad_app)
add_dependencies(app_tests radiosity)

# The floors of ../shared/DESIGN.md: which folder may include which (cmake/FloorsCheck.cmake),
# and a fixture tree with three violations that the check must refuse.
add_test(NAME floors COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/FloorsCheck.cmake)
add_test(NAME floors_detects_violations
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/floors/violation -P ${PROJECT_SOURCE_DIR}/cmake/FloorsCheck.cmake)
set_tests_properties(floors_detects_violations PROPERTIES WILL_FAIL TRUE)
