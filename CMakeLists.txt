cmake_minimum_required(VERSION 3.20)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release by default)" FORCE)
endif()
project(memdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The program ends up at build/memdem.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GSL REQUIRED)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(MPI REQUIRED COMPONENTS C CXX)

add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)

set(MEMDEM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
  "The project's shared/ folder (ground-motion records, reference data); not part of the repository")
# The dependency rule (DESIGN.md): model <- dem, model <- fem_ref, {model, dem, fem_ref} <- compare.
add_subdirectory(model)
add_subdirectory(dem)
add_subdirectory(fem_ref)
add_subdirectory(ccx_ref)
add_subdirectory(compare)

option(MEMDEM_BUILD_TESTS "Build the GoogleTest suites" ON)
if(MEMDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

option(MEMDEM_BUILD_BENCH "Build the Google Benchmark programs" OFF)
if(MEMDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
