# compare: the harness (both solvers on one model, norms, studies, reports, plots) and the memdem program.
file(GLOB compare_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER compare_sources EXCLUDE REGEX ".*/main\\.cpp$")
if(NOT compare_sources)  # a library with no sources yet still configures
  set(compare_sources ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
endif()
add_library(compare STATIC ${compare_sources})
target_include_directories(compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(compare PUBLIC model dem fem_ref ccx_ref CLI11::CLI11 GSL::gsl MPI::MPI_CXX)
# The plot script by absolute path: __FILE__ is relative to the build folder when ccache rewrites paths
# (base_dir), and the program runs from anywhere.
target_compile_definitions(compare PRIVATE
  MEMDEM_PLOT_SCRIPT_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/python/memdem_plots.py")

add_executable(memdem ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
target_link_libraries(memdem PRIVATE compare)

# `memdem --version`: the project version and the checkout's git hash, regenerated at every build (the header
# is rewritten only when they change, so nothing recompiles otherwise).
set(memdem_version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/compare/version.h)
add_custom_target(memdem_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${memdem_version_header}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/version_header.cmake
  BYPRODUCTS ${memdem_version_header}
  COMMENT "memdem version header")
add_dependencies(compare memdem_version)
target_include_directories(compare PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
