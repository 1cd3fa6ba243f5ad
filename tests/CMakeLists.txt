include(GoogleTest)

# vsep_test_support (references, baselines, analytic scenes) is in support/CMakeLists.txt.

# vsep_test_properties(<binary> [MATCHING regex] [LABELS ...] [RUN_SERIAL]
#                      [FIXTURES_REQUIRED name]): properties of the discovered test cases of
# <binary> whose names match (default: all). Discovered tests exist only when ctest runs, so
# the properties are set from an include file that runs after the discovered list (this also
# keeps several labels: gtest_discover_tests passes PROPERTIES through unquoted, which keeps
# only the first). Later calls override earlier ones.
function(vsep_test_properties name)
  cmake_parse_arguments(P "RUN_SERIAL" "MATCHING;FIXTURES_REQUIRED" "LABELS" ${ARGN})
  if(NOT P_MATCHING)
    set(P_MATCHING ".*")
  endif()
  set(props "")
  if(P_LABELS)
    string(APPEND props " LABELS \"${P_LABELS}\"")
  endif()
  if(P_RUN_SERIAL)
    string(APPEND props " RUN_SERIAL TRUE")
  endif()
  if(P_FIXTURES_REQUIRED)
    string(APPEND props " FIXTURES_REQUIRED ${P_FIXTURES_REQUIRED}")
  endif()
  string(MD5 tag "${P_MATCHING}${props}")
  set(file "${CMAKE_CURRENT_BINARY_DIR}/${name}_properties_${tag}.cmake")
  file(WRITE "${file}"
       "foreach(t IN LISTS ${name}_TESTS)\n  if(t MATCHES \"${P_MATCHING}\")\n    set_tests_properties(\"\${t}\" PROPERTIES${props})\n  endif()\nendforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${file}")
endfunction()

# vsep_add_test(<name> SOURCES ... LABELS ...): one GoogleTest binary, each test case a
# ctest test carrying the labels. Labels in use:
#   unit        fast, self-contained; also run under the sanitizers in CI
#   oracle      compared against an external implementation (OctoMap) or exhaustive search
#   regression  golden values on the fixed maps in data/
#   slow        longer than a few seconds; CI runs them only if they fit its budget
#   package     builds a consumer project against the installed CMake package
#   tsan        also built and run under ThreadSanitizer by scripts/test.sh
#   mission     runs the vsep command on a short simulated mission (tens of seconds)
#   timing      asserts a wall-clock contract (left out of the sanitizer builds)
#   known_failure  a check that fails today for a reason stated next to it; run, reported,
#               not counted against CI (scripts/test.sh)
function(vsep_add_test name)
  cmake_parse_arguments(T "" "PREFIX" "SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE vsep_test_support GTest::gtest GTest::gtest_main GTest::gmock)
  vsep_set_warnings(${name})
  # A GTEST_SKIP (e.g. "this CPU has no AVX2") is reported by ctest as skipped, not passed.
  gtest_discover_tests(${name} TEST_PREFIX "${T_PREFIX}" TEST_LIST ${name}_TESTS DISCOVERY_TIMEOUT 60
                       PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  vsep_test_properties(${name} LABELS ${T_LABELS})
endfunction()

vsep_add_test(test_voxel_grid SOURCES test_voxel_grid.cpp LABELS unit)
vsep_add_test(test_planner_parts SOURCES test_time_budget.cpp test_sampling.cpp test_collision.cpp test_tree.cpp
              LABELS unit)
vsep_add_test(test_planner SOURCES test_planner.cpp LABELS unit)
vsep_add_test(test_gaze SOURCES test_gaze.cpp LABELS unit)
vsep_add_test(test_label_quality SOURCES test_label_quality.cpp LABELS unit)
vsep_add_test(test_map_scene SOURCES test_map_scene.cpp LABELS unit oracle)
vsep_add_test(test_saliency_mapping SOURCES test_saliency_mapping.cpp LABELS unit)
vsep_add_test(test_world_scene SOURCES test_world_scene.cpp LABELS unit)
vsep_add_test(test_render SOURCES test_render.cpp LABELS unit)
vsep_add_test(test_sim_world SOURCES test_sim_world.cpp LABELS unit)
vsep_add_test(test_robot SOURCES test_robot.cpp LABELS unit)
vsep_add_test(test_scene_file SOURCES test_scene_file.cpp LABELS unit)
vsep_add_test(test_scenes SOURCES test_scenes.cpp LABELS unit)
vsep_add_test(test_scene_generator SOURCES test_scene_generator.cpp LABELS unit)
vsep_add_test(test_mission_config SOURCES test_mission_config.cpp LABELS unit)

# Gain kernels (issue 6). gen_gain_maps regenerates data/maps/box_room_* (see data/README.md).
vsep_add_test(test_gains SOURCES test_gains.cpp test_gains_rays.cpp LABELS unit)
vsep_add_test(test_gains_maps SOURCES test_gains_maps.cpp LABELS oracle)
vsep_add_test(test_gains_golden SOURCES test_gains_golden.cpp LABELS regression)
add_executable(gen_gain_maps support/gen_gain_maps.cpp)
target_link_libraries(gen_gain_maps PRIVATE vsep_test_support)
vsep_set_warnings(gen_gain_maps)
# gen_env_maps regenerates data/maps/{arena,machine_shop}_half.* (see data/README.md).
add_executable(gen_env_maps tools/gen_env_maps.cpp)
target_link_libraries(gen_env_maps PRIVATE vsep_test_support)
vsep_set_warnings(gen_env_maps)
vsep_add_test(test_saliency SOURCES test_saliency.cpp LABELS unit)
vsep_add_test(test_saliency_photos SOURCES test_saliency_photos.cpp LABELS regression)
vsep_add_test(test_perception SOURCES test_perception.cpp LABELS unit)
# Label regression on data/maps/e_x_start.* and data/scans/e_x_flight (see data/README.md);
# gen_perception_regression regenerates them.
vsep_add_test(test_perception_regression SOURCES test_perception_regression.cpp LABELS regression)
add_executable(gen_perception_regression tools/gen_perception_regression.cpp)
target_link_libraries(gen_perception_regression PRIVATE vsep_test_support)
vsep_set_warnings(gen_perception_regression)
vsep_add_test(test_engine SOURCES test_engine.cpp LABELS unit)
# The deadline contract measures wall time: it runs alone (ctest RUN_SERIAL), not next to
# another test competing for the two cores, and carries the label `timing` so that the
# sanitizer builds (2-10x slower code, by design) leave it out.
vsep_test_properties(test_engine MATCHING "ReturnsWithinFiveMillisecondsOfTheDeadline"
                     LABELS unit timing RUN_SERIAL)
# integrate() against plan() on two threads; scripts/test.sh also runs it in a TSan build.
vsep_add_test(test_engine_threads SOURCES test_engine_threads.cpp LABELS unit)
vsep_add_test(test_engine_threads_tsan SOURCES test_engine_threads.cpp PREFIX "tsan." LABELS tsan)
# What the ThreadSanitizer stage of scripts/test.sh builds: every test labelled tsan.
# (SimRobot's render-ahead is a tbb::task_group, synchronised inside the uninstrumented
# libtbb, so TSan reports TBB's own hand-over as races; test_robot checks it without TSan.)
# The concurrency soak (label soak; a wall-clock contract too, so run alone): 20 s here,
# VSEP_SOAK_SECONDS for a longer run; 40 s under ThreadSanitizer, without the lateness check.
vsep_add_test(test_soak SOURCES test_soak.cpp LABELS soak timing)
vsep_test_properties(test_soak LABELS soak timing RUN_SERIAL)
vsep_add_test(test_soak_tsan SOURCES test_soak.cpp PREFIX "tsan." LABELS tsan)
vsep_test_properties(test_soak_tsan LABELS tsan timing RUN_SERIAL)  # in the Release run too
add_custom_target(tsan_tests DEPENDS test_engine_threads_tsan test_soak_tsan)
vsep_add_test(test_planner_behaviour SOURCES test_planner_behaviour.cpp LABELS unit)
# Fault injection on the file layer (label fault): saves killed by SIGKILL (the child is
# tools/fault_save_loop), write failures on a tmpfs the test mounts (root), reads of files
# replaced or truncated while read.
add_executable(fault_save_loop tools/fault_save_loop.cpp)
target_link_libraries(fault_save_loop PRIVATE vsep::io)
vsep_set_warnings(fault_save_loop)
vsep_add_test(test_fault SOURCES test_fault.cpp LABELS fault)
target_link_libraries(test_fault PRIVATE vsep::octomap_io)
target_compile_definitions(test_fault PRIVATE VSEP_TEST_TOOLS_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_fault fault_save_loop)
# Stored map + seed -> stored first path (data/maps/*.plan_*.csv, written by gen_env_maps).
vsep_add_test(test_planner_regression SOURCES test_planner_regression.cpp LABELS regression)

# Generator of the demo scans in data/scans/room (see data/README.md).
add_executable(generate_room_scans tools/generate_room_scans.cpp)
target_link_libraries(generate_room_scans PRIVATE vsep_test_support)
vsep_set_warnings(generate_room_scans)

# The saliency stages both paths share, against their definitions (the internal header).
vsep_add_test(test_saliency_stages SOURCES test_saliency_stages.cpp LABELS unit)
target_include_directories(test_saliency_stages PRIVATE ${PROJECT_SOURCE_DIR}/kernels/src)
vsep_add_test(test_dda SOURCES test_dda.cpp LABELS unit)
vsep_add_test(test_depth_integration SOURCES test_depth_integration.cpp LABELS unit)
vsep_add_test(test_integration_exhaustive SOURCES test_integration_exhaustive.cpp LABELS unit)
vsep_add_test(test_octomap_oracle SOURCES test_octomap_oracle.cpp LABELS oracle)
vsep_add_test(test_octomap_io SOURCES test_octomap_io.cpp LABELS unit oracle)
target_link_libraries(test_octomap_io PRIVATE vsep::octomap_io)
vsep_add_test(test_map_file SOURCES test_map_file.cpp LABELS unit)
vsep_add_test(test_map_export SOURCES test_map_export.cpp LABELS unit)
vsep_add_test(test_scan_dataset SOURCES test_scan_dataset.cpp LABELS unit)

# The installed package: cmake --install into a temporary prefix, then build and run
# tests/consumer against it with find_package(vsep).
add_test(NAME package.find_package_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DGENERATOR=${CMAKE_GENERATOR}
                 -DBUILD_TYPE=$<IF:$<CONFIG:>,Release,$<CONFIG>>
                 -DPYTHON=${VSEP_PYTHON_EXECUTABLE} -DPYTHON_SITE=${VSEP_PYTHON_SITE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(package.find_package_consumer PROPERTIES LABELS package TIMEOUT 600)

# A short mission end to end through the vsep command (issue 8): two ctest fixtures fly it
# once on one and once on two threads; the test cases check what they wrote.
set(VSEP_MISSION_E2E_DIR "${CMAKE_CURRENT_BINARY_DIR}/mission_e2e")
foreach(threads 1 2)
  add_test(NAME mission.fly_e_x_${threads}thread
           COMMAND vsep run --scene ${PROJECT_SOURCE_DIR}/data/scenes/e_x.yaml
                   --config ${PROJECT_SOURCE_DIR}/data/configs/sim.yaml --planner vsep --seed 3
                   --duration 60 --threads ${threads} --quiet
                   --out ${VSEP_MISSION_E2E_DIR}/threads${threads})
  set_tests_properties(mission.fly_e_x_${threads}thread PROPERTIES
                       LABELS mission FIXTURES_SETUP mission_e2e)
endforeach()
# And vsep compare on one seed of e_x with a --set override (both planners, a few seconds).
add_test(NAME mission.compare_e_x
         COMMAND vsep compare --scenes ${PROJECT_SOURCE_DIR}/data/scenes/e_x.yaml
                 --planners vsep nbvp --seeds 1 --config ${PROJECT_SOURCE_DIR}/data/configs/sim.yaml
                 --set mission.endurance_s=60 --jobs 2 --out ${VSEP_MISSION_E2E_DIR}/compare)
set_tests_properties(mission.compare_e_x PROPERTIES LABELS mission FIXTURES_SETUP mission_e2e)
# vsep campaign end to end (issue 25): a small campaign on generated scenes, resuming, and a
# hang and a collision reported as findings (tests/campaign/campaign_test.sh; about 2 min).
add_test(NAME campaign.end_to_end
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/campaign/campaign_test.sh $<TARGET_FILE:vsep>
                 ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/campaign)
set_tests_properties(campaign.end_to_end PROPERTIES LABELS campaign TIMEOUT 1200)
# The evaluation metrics on analytic scenes counted by hand (N_V, reachable, observable).
vsep_add_test(test_metrics_analytic SOURCES test_metrics_analytic.cpp LABELS unit)
# The observable-volume estimate's frontier method against its exhaustive reference (issue 24):
# a generated room, a small warehouse and the six scenes with their presets (about 45 s).
vsep_add_test(test_observable_frontier SOURCES test_observable_frontier.cpp LABELS slow)
vsep_add_test(test_mission_e2e SOURCES test_mission_e2e.cpp LABELS mission)
target_compile_definitions(test_mission_e2e PRIVATE VSEP_MISSION_E2E_DIR="${VSEP_MISSION_E2E_DIR}")
vsep_test_properties(test_mission_e2e FIXTURES_REQUIRED mission_e2e)
# vsep labels on that mission: the painting, e_x's one salient object, is listed as such. In sh,
# so that the exit code counts (PASS_REGULAR_EXPRESSION would ignore it).
add_test(NAME mission.labels_e_x
         COMMAND sh -c "set -e; d=${VSEP_MISSION_E2E_DIR}; rm -f $d/labels.json; \
$<TARGET_FILE:vsep> labels $d/threads1 --every 4 --json $d/labels.json > $d/labels.txt; \
grep -Eq 'painting +yes +[0-9.]+% +[0-9.]+% +[0-9.]+%' $d/labels.txt; \
grep -Eq 'kept pixels on ground-truth salient objects: [0-9.]+ %' $d/labels.txt; \
grep -q 'wrote .*labels.json' $d/labels.txt; test -s $d/labels.json")
set_tests_properties(mission.labels_e_x PROPERTIES LABELS mission FIXTURES_REQUIRED mission_e2e)
# vsep run's output directory is complete or absent: a directory that is not a mission's is
# refused before the flight (its files stay), and a VSEP mission paired with an NBVP mission
# that has no outputs fails naming it, with nothing written.
add_test(NAME cli.run_out_and_pairing
         COMMAND sh -c "d=${CMAKE_CURRENT_BINARY_DIR}/cli_run_out; rm -rf $d; mkdir -p $d/mine; echo keep > $d/mine/notes.txt; \
if $<TARGET_FILE:vsep> run --scene ${PROJECT_SOURCE_DIR}/data/scenes/e_x.yaml --duration 5 --quiet --out $d/mine 2> $d/err1.txt; then exit 1; fi; \
grep -q 'holds notes.txt, which is not a mission.s output' $d/err1.txt && test \"$(cat $d/mine/notes.txt)\" = keep || exit 1; \
if $<TARGET_FILE:vsep> run --scene ${PROJECT_SOURCE_DIR}/data/scenes/e_x.yaml --quiet --out $d/vsep --endurance-of $d/nbvp --endurance-ratio 1.5 2> $d/err2.txt; then exit 1; fi; \
grep -q 'paired with (.*/nbvp) has no metrics.json' $d/err2.txt && test ! -e $d/vsep && test -z \"$(ls $d | grep partial)\"")
set_tests_properties(cli.run_out_and_pairing PROPERTIES LABELS unit)
# The same comparison by hand (issue 27): --backend list writes the mission list, any tool runs
# the lines (here xargs, NBVP lines before VSEP lines), --collect summarises; summary.json
# equals the local run's above except in wall-clock fields.
add_test(NAME mission.compare_by_hand
         COMMAND sh -c "set -e; d=${VSEP_MISSION_E2E_DIR}/compare_by_hand; rm -rf $d; \
$<TARGET_FILE:vsep> compare --scenes ${PROJECT_SOURCE_DIR}/data/scenes/e_x.yaml --planners vsep nbvp --seeds 1 \
 --config ${PROJECT_SOURCE_DIR}/data/configs/sim.yaml --set mission.endurance_s=60 --backend list --out $d; \
test $(wc -l < $d/missions.txt) -eq 2; test ! -e $d/summary.json; \
grep ' --planner nbvp ' $d/missions.txt | xargs -I{} sh -c {}; grep ' --planner vsep ' $d/missions.txt | xargs -I{} sh -c {}; \
$<TARGET_FILE:vsep> compare --collect $d; \
python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/same_summary.py ${VSEP_MISSION_E2E_DIR}/compare/summary.json $d/summary.json")
set_tests_properties(mission.compare_by_hand PROPERTIES LABELS mission FIXTURES_REQUIRED mission_e2e
                     DEPENDS mission.compare_e_x)
# vsep compare --backend slurm on a one-node cluster that the test starts on 127.0.0.1 and stops
# (tests/slurm/compare_on_slurm.sh): a killed array task is reported and resubmitted, and the
# summary equals the local one. Registered where Slurm is installed (install-deps.sh --slurm);
# scripts/test.sh runs it as its own stage with --no-tests=error.
find_program(VSEP_SLURMCTLD slurmctld PATHS /usr/sbin)
find_program(VSEP_MUNGED munged PATHS /usr/sbin)
if(VSEP_SLURMCTLD AND VSEP_MUNGED)
  add_test(NAME slurm.compare
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/compare_on_slurm.sh $<TARGET_FILE:vsep>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/slurm_compare)
  set_tests_properties(slurm.compare PROPERTIES LABELS slurm TIMEOUT 900 RUN_SERIAL TRUE
                       ENVIRONMENT "PATH=/usr/sbin:/usr/bin:/sbin:/bin:$ENV{PATH}")
endif()
# vsep map: counts per state and a small render + PLY of a stored map.
add_test(NAME cli.map_render_ply
         COMMAND sh -c "set -e; d=${CMAKE_CURRENT_BINARY_DIR}; rm -f $d/cli_map.png $d/cli_map.ply; \
$<TARGET_FILE:vsep> map ${PROJECT_SOURCE_DIR}/data/maps/box_room_half.vsepmap --size 160x100 \
 --render $d/cli_map.png --ply $d/cli_map.ply > $d/cli_map.txt; \
grep -Eq 'occupied-salient +113 +238' $d/cli_map.txt; \
grep -q 'wrote .*cli_map.ply: 2304 occupied voxels' $d/cli_map.txt; \
grep -q 'wrote .*cli_map.png: 160x100' $d/cli_map.txt; test -s $d/cli_map.png; test -s $d/cli_map.ply")
set_tests_properties(cli.map_render_ply PROPERTIES LABELS unit)
# Every other subcommand through the command line, and bad arguments: non-zero, a message
# naming the problem, nothing written (tests/cli/cli_commands.sh).
add_test(NAME cli.commands
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_commands.sh $<TARGET_FILE:vsep>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_commands)
set_tests_properties(cli.commands PROPERTIES LABELS unit)
# vsep map --bt / --ot, then --from-bt of the .bt: the counts OctoMap's leaves carry are the
# stored ones (arena_half: 3746 occupied, 7209 free), and a wrong resolution is refused with
# nothing written. In sh, so that every step's exit code counts (no PASS_REGULAR_EXPRESSION).
add_test(NAME cli.map_octomap
         COMMAND sh -c "set -e; m=${PROJECT_SOURCE_DIR}/data/maps/arena_half.vsepmap; d=${CMAKE_CURRENT_BINARY_DIR}; \
$<TARGET_FILE:vsep> map $m --bt $d/cli_map.bt --ot $d/cli_map.ot > $d/cli_map_bt.txt; \
grep -q 'wrote .*cli_map.bt: OcTree, 3746 occupied and 7209 free leaves' $d/cli_map_bt.txt; \
$<TARGET_FILE:vsep> map --from-bt $d/cli_map.bt --bounds 0,0,0,11,6,2 --out $d/cli_map_from_bt.vsepmap > $d/cli_map_from_bt.txt; \
grep -q 'r = 0.2 m, 10955 cells imported, 0 outside' $d/cli_map_from_bt.txt; \
grep -Eq 'occupied-normal +1904 +3746' $d/cli_map_from_bt.txt; \
rm -f $d/cli_bad.vsepmap; \
if $<TARGET_FILE:vsep> map --from-bt $d/cli_map.bt --bounds 0,0,0,11,6,2 --resolution 0.1 --out $d/cli_bad.vsepmap; then exit 1; fi; \
test ! -e $d/cli_bad.vsepmap")
set_tests_properties(cli.map_octomap PROPERTIES LABELS unit)

# The Python module against the command (tests/python): pytest, with the module from the build
# tree. A collection of zero tests exits 5 and fails.
if(VSEP_BUILD_PYTHON)
  add_test(NAME python.pytest
           COMMAND ${VSEP_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python.pytest PROPERTIES LABELS python
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;VSEP_BIN=$<TARGET_FILE:vsep>")
endif()

# A smoke run of every benchmark (issue 28), as short as Google Benchmark allows (one timed
# iteration, after the warm call of the comparing benchmarks): each must run without an
# error (SkipWithError prints "ERROR OCCURRED" and exits 0, so the output is checked), all of
# them must be there, and the ratio benchmarks must print their per-core lines. Not a
# measurement: the numbers of this run mean nothing.
if(TARGET vsep_bench)
  add_test(NAME bench.smoke
           COMMAND sh -c "set -e; out=${PROJECT_BINARY_DIR}/bench/bench_smoke.txt; rm -f $out; \
$<TARGET_FILE:vsep_bench> --benchmark_min_time=0.000001 > $out 2>&1; \
if grep -q 'ERROR OCCURRED' $out; then grep 'ERROR OCCURRED' $out; exit 1; fi; \
n=$(grep -c '^BM_' $out); echo \"$n benchmarks ran\"; test $n -ge 114; \
grep -q '^explo_octomap_nbvp_over_vsep_1thread ' $out; \
grep -q '^PlanIteration nbvp_octomap / vsep_1thread ' $out; \
grep -q '^PlanIteration nbvp_mode_octomap / nbvp_mode_vsep_1thread ' $out; \
grep -q '^BM_Perception/vsep_moving/' $out")
  set_tests_properties(bench.smoke PROPERTIES LABELS bench TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The ROS 1 parts (issue 23; built when Debian's ROS 1 packages are there, VSEP_ROS): the
# message and TF layer (with tf2's BufferCore as the oracle), the mission -> bag -> replay
# round trip (bit-identical), bags written by python3-rosbag against `vsep integrate`, broken
# bags, and the node for real on a ROS master it starts on 127.0.0.1.
if(VSEP_WITH_ROS1)
  vsep_add_test(test_ros1 SOURCES ros/test_ros1.cpp LABELS unit ros)
  target_link_libraries(test_ros1 PRIVATE vsep_ros1)
  # tf2's headers are ROS 1 messages: C++17, without vsep's C++20 test support.
  add_executable(test_tf_oracle ros/test_tf_oracle.cpp)
  set_target_properties(test_tf_oracle PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(test_tf_oracle SYSTEM PRIVATE ${VSEP_ROS1_INCLUDE_DIRS})
  target_link_libraries(test_tf_oracle PRIVATE vsep_ros1 ${VSEP_LIB_tf2} ${VSEP_ROSBAG_LIBRARIES}
                                               GTest::gtest GTest::gtest_main)
  vsep_set_warnings(test_tf_oracle)
  gtest_discover_tests(test_tf_oracle TEST_LIST test_tf_oracle_TESTS DISCOVERY_TIMEOUT 60)
  vsep_test_properties(test_tf_oracle LABELS oracle ros)
  foreach(t record_replay scan_bag)
    add_test(NAME ros.${t}
             COMMAND sh ${PROJECT_SOURCE_DIR}/tests/ros/${t}.sh $<TARGET_FILE:vsep>
                     ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ros_${t})
    set_tests_properties(ros.${t} PROPERTIES LABELS "ros;regression" TIMEOUT 600)
  endforeach()
  add_test(NAME ros.node
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/ros/node_test.sh $<TARGET_FILE:vsep>
                   $<TARGET_FILE:vsep_ros> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ros_node)
  set_tests_properties(ros.node PROPERTIES LABELS ros TIMEOUT 600 RUN_SERIAL TRUE)
endif()
