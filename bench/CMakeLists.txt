# All benchmarks are one Google Benchmark binary: build/bench/vsep_bench.
# Benchmarks that compare implementations on the same input are named BM_<Name>/<impl>.
# References, baselines and analytic scenes come from vsep_test_support (tests/support).
add_executable(vsep_bench)
target_sources(vsep_bench PRIVATE
  bench_voxel_grid.cpp
  bench_integrate.cpp
  bench_save_load.cpp
  bench_render.cpp
  bench_gains.cpp
  bench_plan.cpp
  bench_map_scene.cpp
  bench_saliency_projection.cpp
  bench_saliency.cpp
  bench_perception.cpp
  bench_observable.cpp
)
target_link_libraries(vsep_bench PRIVATE vsep_test_support benchmark::benchmark benchmark::benchmark_main)
vsep_set_warnings(vsep_bench)

# Its smoke test (every benchmark once, in CI) is bench.smoke in tests/CMakeLists.txt.
