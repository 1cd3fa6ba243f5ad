add_library(vsep_engine STATIC)
add_library(vsep::engine ALIAS vsep_engine)
set_target_properties(vsep_engine PROPERTIES EXPORT_NAME engine OUTPUT_NAME vsep_engine)

configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
target_sources(vsep_engine PRIVATE
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  src/motion.cpp
  src/planner/collision.cpp
  src/planner/sampling.cpp
  src/planner/time_budget.cpp
  src/planner/tree.cpp
  src/planner/batch_pipeline.cpp
  src/planner/iteration.cpp
  src/planner/planner.cpp
  src/planner/gaze.cpp
  src/perception.cpp
  src/config.cpp
  src/engine.cpp
)
target_include_directories(vsep_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vsep_engine PUBLIC vsep::kernels)
vsep_set_warnings(vsep_engine)

install(TARGETS vsep_engine EXPORT vsepTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
