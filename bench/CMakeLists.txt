# Floor 4, beside the command: `radiosity bench`, experiments and benchmark sweeps.
file(GLOB RAD_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rad_bench STATIC ${RAD_BENCH_SOURCES})
target_include_directories(rad_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rad_bench PUBLIC rad_app)
