# Test support library: reference implementations, baselines and analytic scenes shared by
# the tests and the benchmarks (nvblox style: the slow reference lives next to the tests of
# the fast kernel). Built whenever tests or benchmarks are.
add_library(vsep_test_support STATIC)
target_sources(vsep_test_support PRIVATE
  test_paths.cpp
  mapping_scenes.cpp
  gain_reference.cpp
  nbvp_octomap.cpp
  gain_maps.cpp
  env_maps.cpp
  sim_frames.cpp
  room_scene.cpp
  reference_dda.cpp
  octomap_reference.cpp
  demo_scans.cpp
  reference_integration.cpp
  perception_regression.cpp
  map_scene_backends.cpp
  map_scene_masks.cpp
  map_scene_quads.cpp
)
target_include_directories(vsep_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(vsep_test_support PUBLIC VSEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vsep_test_support PUBLIC vsep::io vsep::sim octomap octomath)
vsep_set_warnings(vsep_test_support)
