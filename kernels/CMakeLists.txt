add_library(vsep_kernels STATIC)
add_library(vsep::kernels ALIAS vsep_kernels)
set_target_properties(vsep_kernels PROPERTIES EXPORT_NAME kernels OUTPUT_NAME vsep_kernels)

target_sources(vsep_kernels PRIVATE
  src/geometry.cpp
  src/voxel_grid.cpp
  src/integration/dispatch.cpp
  src/integration/dense_scan.cpp
  src/integration/slab_walk.cpp
  src/map_scene.cpp
  src/embree_device.cpp
  src/map_scene_user.cpp
  src/saliency_projection.cpp
  src/inhibition.cpp
  src/frustum.cpp
  src/ray_set.cpp
  src/gains/dispatch.cpp
  src/gains/prepared_grid.cpp
  src/gains/shadow_scan.cpp
  src/gains/ray_march.cpp
  src/gains/saliency_walk.cpp
  src/saliency.cpp
  src/saliency_reference.cpp
  src/saliency_stages.cpp
)
target_include_directories(vsep_kernels PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vsep_kernels PUBLIC
  Eigen3::Eigen TBB::tbb tsl::robin_map vsep::opencv_core vsep::opencv_imgproc embree)
vsep_set_warnings(vsep_kernels)

install(TARGETS vsep_kernels EXPORT vsepTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
