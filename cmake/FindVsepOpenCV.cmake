# Finds only the OpenCV modules vsep uses (core, imgproc, imgcodecs) and defines
# imported targets vsep::opencv_<module>.
#
# Debian's per-module -dev packages (libopencv-core-dev, ...) ship headers and libraries
# but not OpenCVConfig.cmake (that comes with the full libopencv-dev meta package), so we
# locate them directly. If a full OpenCV CMake package is present it is used instead.
include(FindPackageHandleStandardArgs)

set(_vsep_opencv_modules core imgproc imgcodecs)

find_package(OpenCV 4 QUIET CONFIG COMPONENTS ${_vsep_opencv_modules})
if(OpenCV_FOUND)
  foreach(m IN LISTS _vsep_opencv_modules)
    if(NOT TARGET vsep::opencv_${m})
      add_library(vsep::opencv_${m} INTERFACE IMPORTED)
      set_target_properties(vsep::opencv_${m} PROPERTIES INTERFACE_LINK_LIBRARIES opencv_${m})
    endif()
  endforeach()
  set(VsepOpenCV_FOUND TRUE)
  set(VsepOpenCV_VERSION ${OpenCV_VERSION})
  return()
endif()

find_path(VsepOpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_vsep_opencv_libvars)
foreach(m IN LISTS _vsep_opencv_modules)
  find_library(VsepOpenCV_${m}_LIBRARY NAMES opencv_${m})
  list(APPEND _vsep_opencv_libvars VsepOpenCV_${m}_LIBRARY)
endforeach()

if(VsepOpenCV_INCLUDE_DIR AND EXISTS "${VsepOpenCV_INCLUDE_DIR}/opencv2/core/version.hpp")
  file(STRINGS "${VsepOpenCV_INCLUDE_DIR}/opencv2/core/version.hpp" _v REGEX
       "#define CV_VERSION_(MAJOR|MINOR|REVISION) ")
  string(REGEX REPLACE ".*MAJOR ([0-9]+).*MINOR ([0-9]+).*REVISION ([0-9]+).*" "\\1.\\2.\\3"
                       VsepOpenCV_VERSION "${_v}")
endif()

find_package_handle_standard_args(VsepOpenCV
  REQUIRED_VARS VsepOpenCV_INCLUDE_DIR ${_vsep_opencv_libvars}
  VERSION_VAR VsepOpenCV_VERSION)

if(VsepOpenCV_FOUND)
  foreach(m IN LISTS _vsep_opencv_modules)
    if(NOT TARGET vsep::opencv_${m})
      add_library(vsep::opencv_${m} UNKNOWN IMPORTED)
      set_target_properties(vsep::opencv_${m} PROPERTIES
        IMPORTED_LOCATION "${VsepOpenCV_${m}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${VsepOpenCV_INCLUDE_DIR}")
    endif()
  endforeach()
  set_property(TARGET vsep::opencv_imgproc APPEND PROPERTY INTERFACE_LINK_LIBRARIES vsep::opencv_core)
  set_property(TARGET vsep::opencv_imgcodecs APPEND PROPERTY INTERFACE_LINK_LIBRARIES
               vsep::opencv_imgproc vsep::opencv_core)
endif()
mark_as_advanced(VsepOpenCV_INCLUDE_DIR ${_vsep_opencv_libvars})
