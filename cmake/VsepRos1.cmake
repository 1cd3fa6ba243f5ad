# Finds Debian 12's ROS 1 packages (scripts/install-deps.sh --ros) for the optional ROS parts,
# according to VSEP_ROS (AUTO, ON, OFF). Sets VSEP_WITH_ROS1 and, when it is on:
#   VSEP_ROS1_INCLUDE_DIRS   the message and rosbag headers (and Boost's, which they use)
#   VSEP_ROSBAG_LIBRARIES    reading and writing bags: rosbag_storage and serialisation
#   VSEP_ROSCPP_LIBRARIES    the node: roscpp, tf2_ros and what they need
set(VSEP_WITH_ROS1 OFF)
if(VSEP_ROS STREQUAL "OFF")
  message(STATUS "vsep: ROS 1 parts off (VSEP_ROS=OFF)")
  return()
endif()

set(_vsep_ros_missing "")
foreach(_h rosbag/bag.h ros/ros.h sensor_msgs/Image.h nav_msgs/Path.h tf2_msgs/TFMessage.h
        geometry_msgs/TransformStamped.h trajectory_msgs/MultiDOFJointTrajectory.h
        visualization_msgs/MarkerArray.h std_msgs/String.h tf2_ros/transform_listener.h
        boost/shared_ptr.hpp)
  string(MAKE_C_IDENTIFIER "VSEP_HDR_${_h}" _var)
  find_path(${_var} ${_h})
  if(NOT ${_var})
    list(APPEND _vsep_ros_missing ${_h})
  endif()
endforeach()
# rosbag/bag.h includes Debian's pluginlib, which is ROS 2's (nested include directories).
set(VSEP_ROS1_EXTRA_INCLUDE_DIRS "")
foreach(_pair "pluginlib/class_loader.hpp;pluginlib"
              "class_loader/multi_library_class_loader.hpp;class_loader"
              "ament_index_cpp/get_resource.hpp;ament_index_cpp"
              "rcpputils/shared_library.hpp;rcpputils" "rcutils/logging_macros.h;rcutils")
  list(GET _pair 0 _h)
  list(GET _pair 1 _suffix)
  string(MAKE_C_IDENTIFIER "VSEP_HDR_${_h}" _var)
  find_path(${_var} ${_h} PATH_SUFFIXES ${_suffix})
  if(${_var})
    list(APPEND VSEP_ROS1_EXTRA_INCLUDE_DIRS ${${_var}})
  else()
    list(APPEND _vsep_ros_missing ${_h})
  endif()
endforeach()
# _vsep_find_libraries(OUT lib...): OUT gets the found libraries; the others are missing.
macro(_vsep_find_libraries out)
  set(${out} "")
  foreach(_l ${ARGN})
    find_library(VSEP_LIB_${_l} ${_l})
    if(VSEP_LIB_${_l})
      list(APPEND ${out} ${VSEP_LIB_${_l}})
    else()
      list(APPEND _vsep_ros_missing lib${_l})
    endif()
  endforeach()
endmacro()
_vsep_find_libraries(VSEP_ROSBAG_LIBRARIES rosbag_storage roscpp_serialization rostime cpp_common
                     console_bridge)
_vsep_find_libraries(VSEP_ROSCPP_LIBRARIES roscpp rosconsole xmlrpcpp tf2_ros tf2)

if(_vsep_ros_missing)
  if(VSEP_ROS STREQUAL "ON")
    message(FATAL_ERROR "vsep: VSEP_ROS=ON but these are missing: ${_vsep_ros_missing} "
                        "(scripts/install-deps.sh --ros installs them)")
  endif()
  message(STATUS "vsep: ROS 1 parts off (not found: ${_vsep_ros_missing}; "
                 "scripts/install-deps.sh --ros installs them)")
  return()
endif()
set(VSEP_ROS1_INCLUDE_DIRS ${VSEP_HDR_rosbag_bag_h} ${VSEP_ROS1_EXTRA_INCLUDE_DIRS})
list(REMOVE_DUPLICATES VSEP_ROS1_INCLUDE_DIRS)
set(VSEP_WITH_ROS1 ON)
message(STATUS "vsep: ROS 1 parts on (vsep replay, vsep run --record-bag, vsep_ros)")
