# All benchmarks are one Google Benchmark binary: build/bench/vsep_bench.
# Benchmarks that compare implementations on the same input are named BM_<Name>/<impl>.
add_executable(vsep_bench)
target_sources(vsep_bench PRIVATE
  bench_voxel_grid.cpp
  bench_saliency.cpp
)
target_link_libraries(vsep_bench PRIVATE vsep::io benchmark::benchmark benchmark::benchmark_main octomap octomath)
target_compile_definitions(vsep_bench PRIVATE VSEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vsep_set_warnings(vsep_bench)
