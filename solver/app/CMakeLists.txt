# Floor 4: the radiosity command.
execute_process(COMMAND git describe --always --dirty --abbrev=12
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE RADIOSITY_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RADIOSITY_GIT_REVISION)
  set(RADIOSITY_GIT_REVISION unknown)
endif()

file(GLOB RAD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM RAD_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(rad_app STATIC ${RAD_APP_SOURCES})
target_include_directories(rad_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rad_app PUBLIC rad_raster)
target_compile_definitions(rad_app PRIVATE RADIOSITY_GIT_REVISION="${RADIOSITY_GIT_REVISION}")

add_executable(radiosity main.cpp)
target_link_libraries(radiosity PRIVATE rad_app rad_bench)
set_target_properties(radiosity PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
