# All benchmarks are one Google Benchmark binary: build/bench/vsep_bench.
# Benchmarks that compare implementations on the same input are named BM_<Name>/<impl>.
add_executable(vsep_bench)
target_sources(vsep_bench PRIVATE
  bench_voxel_grid.cpp
  bench_gains.cpp
)
target_link_libraries(vsep_bench PRIVATE vsep::io benchmark::benchmark benchmark::benchmark_main octomap octomath)
# The gain benchmarks share the exhaustive references, the OctoMap baseline and the map
# generator with the tests (compiled here too, so the bench builds with VSEP_BUILD_TESTS=OFF).
target_sources(vsep_bench PRIVATE
  ../tests/support/test_paths.cpp
  ../tests/support/gain_reference.cpp
  ../tests/support/nbvp_octomap.cpp
  ../tests/support/gain_maps.cpp
)
target_include_directories(vsep_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(vsep_bench PRIVATE VSEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vsep_set_warnings(vsep_bench)
