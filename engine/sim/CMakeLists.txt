# vsep::sim — the simulator (world, world scene, renderer, camera, robot, textures), the
# mission loop and the metrics. Built on the flight library; flight software never links it.
add_library(vsep_sim STATIC)
add_library(vsep::sim ALIAS vsep_sim)
set_target_properties(vsep_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME vsep_sim)

target_sources(vsep_sim PRIVATE
  src/world_scene.cpp
  src/render.cpp
  src/texture.cpp
  src/world.cpp
  src/camera.cpp
  src/robot.cpp
  src/mission.cpp
  src/metrics.cpp
)
target_include_directories(vsep_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vsep_sim
  PUBLIC vsep::engine vsep::opencv_core
  PRIVATE embree TBB::tbb vsep::opencv_imgproc)
vsep_set_warnings(vsep_sim)

install(TARGETS vsep_sim EXPORT vsepTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
