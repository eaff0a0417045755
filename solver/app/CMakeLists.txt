# Floor 4: the radiosity command.
set(RADIOSITY_REVISION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.h)
add_custom_target(rad_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${RADIOSITY_REVISION_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${RADIOSITY_REVISION_HEADER}
  COMMENT "git revision")

file(GLOB RAD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM RAD_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(rad_app STATIC ${RAD_APP_SOURCES})
target_include_directories(rad_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rad_app PUBLIC rad_raster)
add_dependencies(rad_app rad_git_revision)
target_include_directories(rad_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(radiosity main.cpp)
target_link_libraries(radiosity PRIVATE rad_app rad_bench)
set_target_properties(radiosity PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
