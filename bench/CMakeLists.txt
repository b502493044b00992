# bench: the DEM benchmark suite of issue 7. Google Benchmark microbenchmarks of the bond law and of a full
# step (dem_kernels_bench) and the whole-run scaling program (dem_scaling). Built with -DMEMDEM_BUILD_BENCH=ON;
# scripts/bench.sh builds, runs and summarises them. dem_static: the static relaxation of issue 13 (item 2.2),
# driven by bench/static_relaxation.py.
find_package(benchmark REQUIRED)

add_executable(dem_kernels_bench dem_kernels_bench.cpp)
target_link_libraries(dem_kernels_bench PRIVATE dem model benchmark::benchmark)
target_compile_options(dem_kernels_bench PRIVATE $<$<CONFIG:Release>:-O3>)

add_executable(dem_scaling dem_scaling.cpp)
target_link_libraries(dem_scaling PRIVATE dem model CLI11::CLI11)
target_compile_options(dem_scaling PRIVATE $<$<CONFIG:Release>:-O3>)

add_executable(dem_static dem_static.cpp)
target_link_libraries(dem_static PRIVATE dem model CLI11::CLI11)
target_compile_options(dem_static PRIVATE $<$<CONFIG:Release>:-O3>)
