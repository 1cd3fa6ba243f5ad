# Coverage-guided fuzz targets (libFuzzer), one per entry point that takes outside data;
# built only with -DVSEP_FUZZ=ON and clang (README.md here). Every vsep object of this build
# carries ASan + UBSan and libFuzzer's coverage (top-level CMakeLists.txt).
#
# ctest, label fuzz:
#   fuzz.<target>  replays the stored crash inputs (regressions/<target>/), then fuzzes for
#                  VSEP_FUZZ_SECONDS (default 30) from the seed corpus (corpus/<target>/) and
#                  the inputs earlier runs of this build found (build-dir/fuzz-work/<target>/).
set(VSEP_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz.<target> test fuzzes for")

add_custom_target(fuzz_targets)
function(vsep_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE VSEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  vsep_set_warnings(fuzz_${name})
  add_dependencies(fuzz_targets fuzz_${name})
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}> ${name}
                   ${VSEP_FUZZ_SECONDS} ${CMAKE_CURRENT_BINARY_DIR}/fuzz-work)
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 900)
endfunction()

vsep_add_fuzzer(scene LIBS vsep::io vsep::sim)
vsep_add_fuzzer(mission_config LIBS vsep::io)
vsep_add_fuzzer(map_file LIBS vsep::io)
vsep_add_fuzzer(scan_dataset LIBS vsep::io)
vsep_add_fuzzer(saliency LIBS vsep::engine vsep::opencv_imgcodecs)
vsep_add_fuzzer(engine LIBS vsep::engine)
vsep_add_fuzzer(plan LIBS vsep::engine vsep::io)
vsep_add_fuzzer(octomap LIBS vsep::octomap_io)
if(VSEP_WITH_ROS1)
  vsep_add_fuzzer(bag LIBS vsep_ros1)
endif()

# Writes the binary seeds of corpus/ (maps, OctoMap trees, bags, images); see README.md.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE vsep::octomap_io vsep::engine
                      $<$<BOOL:${VSEP_WITH_ROS1}>:vsep_ros1>)
target_compile_definitions(fuzz_make_seeds PRIVATE VSEP_WITH_ROS1=$<BOOL:${VSEP_WITH_ROS1}>
                           VSEP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
vsep_set_warnings(fuzz_make_seeds)
