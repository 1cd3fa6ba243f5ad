# All benchmarks are one Google Benchmark binary: build/bench/vsep_bench.
# Benchmarks that compare implementations on the same input are named BM_<Name>/<impl>.
add_executable(vsep_bench)
target_sources(vsep_bench PRIVATE
  bench_voxel_grid.cpp
  bench_integrate.cpp
  bench_save_load.cpp
)
# Frozen inputs and the OctoMap baseline come from the test support sources (built here
# too, so the bench does not depend on VSEP_BUILD_TESTS).
target_sources(vsep_bench PRIVATE
  ${PROJECT_SOURCE_DIR}/tests/support/room_scene.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/octomap_reference.cpp
)
target_include_directories(vsep_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vsep_bench PRIVATE vsep::io benchmark::benchmark benchmark::benchmark_main octomap octomath)
target_compile_definitions(vsep_bench PRIVATE VSEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vsep_set_warnings(vsep_bench)
# Map scene and saliency mapping (issue #5); the analytic rooms come from the test support.
target_sources(vsep_bench PRIVATE bench_map_scene.cpp bench_saliency_projection.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/mapping_scenes.cpp)
target_include_directories(vsep_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
