add_library(vsep_io STATIC)
add_library(vsep::io ALIAS vsep_io)
set_target_properties(vsep_io PROPERTIES EXPORT_NAME io OUTPUT_NAME vsep_io)

target_sources(vsep_io PRIVATE
  src/map_export.cpp
  src/map_file.cpp
  src/scan_dataset.cpp
  src/scene_file.cpp
  src/scene_generator.cpp
  src/warehouse_generator.cpp
)
target_sources(vsep_io PRIVATE src/atomic_file.cpp src/mission_config.cpp src/mission_report.cpp)
target_include_directories(vsep_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vsep_io
  PUBLIC vsep::sim vsep::opencv_imgcodecs yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE tinyobjloader::tinyobjloader)
vsep_set_warnings(vsep_io)

install(TARGETS vsep_io EXPORT vsepTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# octomap_io.hpp belongs to vsep_octomap_io, which is not installed (the CLI's and the tests').
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "octomap_io.hpp" EXCLUDE)

# The command-line tool: build/vsep
# What `vsep run` and the Python module's run_mission() share: flying one mission and writing
# its outputs (app/run_support.hpp). Not installed.
add_library(vsep_run_support STATIC app/run_support.cpp app/images.cpp)
target_include_directories(vsep_run_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(vsep_run_support PUBLIC vsep::io vsep::sim vsep::opencv_imgproc)
vsep_set_warnings(vsep_run_support)

add_executable(vsep app/main.cpp)
target_sources(vsep PRIVATE app/cmd_render.cpp app/cmd_scene.cpp)
target_sources(vsep PRIVATE app/cmd_saliency.cpp)
target_sources(vsep PRIVATE app/cmd_run.cpp app/cmd_compare.cpp app/plots.cpp)
target_sources(vsep PRIVATE app/compare_plan.cpp app/compare_slurm.cpp app/slurm.cpp)
target_sources(vsep PRIVATE app/cmd_integrate.cpp)
target_sources(vsep PRIVATE app/cmd_map.cpp app/cmd_labels.cpp)
target_sources(vsep PRIVATE app/cmd_generate.cpp app/cmd_campaign.cpp)
target_link_libraries(vsep PRIVATE vsep_run_support vsep::io vsep::sim CLI11::CLI11)
set_target_properties(vsep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
vsep_set_warnings(vsep)
install(TARGETS vsep RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# OctoMap files in and out (octomap_io.hpp): its own library, so that vsep::io and
# find_package(vsep) users do not need OctoMap.
find_package(octomap REQUIRED)
add_library(vsep_octomap_io STATIC src/octomap_io.cpp)
add_library(vsep::octomap_io ALIAS vsep_octomap_io)
set_target_properties(vsep_octomap_io PROPERTIES EXPORT_NAME octomap_io OUTPUT_NAME vsep_octomap_io)
target_link_libraries(vsep_octomap_io PUBLIC vsep::io octomap octomath)
vsep_set_warnings(vsep_octomap_io)
target_link_libraries(vsep PRIVATE vsep::octomap_io)
