# ROS 1 integration (optional, VSEP_ROS): `vsep replay`, `vsep run --record-bag` and the
# vsep_ros node. Built from Debian's ROS 1 packages (scripts/install-deps.sh --ros), without a
# catkin workspace. Nothing here is part of the installed library: vsep::kernels, vsep::engine,
# vsep::sim and vsep::io, and find_package(vsep), stay free of ROS.

# ROS 1's message headers do not compile as C++20 (bag_io.hpp says why): the one library that
# includes them for bags is C++17 and shows plain structs to the rest.
add_library(vsep_ros1_bag STATIC src/bag_io.cpp src/ros_msgs.cpp)
set_target_properties(vsep_ros1_bag PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(vsep_ros1_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vsep_ros1_bag SYSTEM PRIVATE ${VSEP_ROS1_INCLUDE_DIRS})
target_link_libraries(vsep_ros1_bag PUBLIC vsep::kernels PRIVATE ${VSEP_ROSBAG_LIBRARIES})
vsep_set_warnings(vsep_ros1_bag)

# vsep_ros1: messages, TF, replay and recording (C++20, no ROS header); needs rosbag_storage
# through vsep_ros1_bag, not roscpp (no master).
add_library(vsep_ros1 STATIC src/messages.cpp src/tf_tree.cpp src/replay.cpp
                              src/bag_recorder.cpp)
target_include_directories(vsep_ros1 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vsep_ros1 PUBLIC vsep_ros1_bag vsep::io vsep::sim)
vsep_set_warnings(vsep_ros1)

# The vsep command's ROS subcommands.
target_sources(vsep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app/cmd_replay.cpp)
target_compile_definitions(vsep PRIVATE VSEP_HAVE_ROS1=1)
target_link_libraries(vsep PRIVATE vsep_ros1)

# The node: build/vsep_ros. Its ROS side (ros_io.cpp) is C++17 like vsep_ros1_bag.
add_library(vsep_ros_io STATIC node/ros_io.cpp)
set_target_properties(vsep_ros_io PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_include_directories(vsep_ros_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              ${CMAKE_CURRENT_SOURCE_DIR}/node)
target_include_directories(vsep_ros_io SYSTEM PRIVATE ${VSEP_ROS1_INCLUDE_DIRS})
target_link_libraries(vsep_ros_io PUBLIC vsep::kernels PRIVATE vsep_ros1_bag ${VSEP_ROSCPP_LIBRARIES}
                                                             ${VSEP_ROSBAG_LIBRARIES})
vsep_set_warnings(vsep_ros_io)
add_executable(vsep_ros node/vsep_node.cpp)
target_link_libraries(vsep_ros PRIVATE vsep_ros1 vsep_ros_io vsep_run_support CLI11::CLI11)
set_target_properties(vsep_ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
vsep_set_warnings(vsep_ros)
