cmake_minimum_required(VERSION 3.22)
project(vsep VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Visual saliency-aware receding-horizon exploration engine")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VSEP_BUILD_TESTS "Build the test suite" ON)
option(VSEP_BUILD_BENCH "Build the Google Benchmark suite (build/bench/vsep_bench)" ON)
option(VSEP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VSEP_TSAN "Build with ThreadSanitizer (exclusive with VSEP_SANITIZE)" OFF)
option(VSEP_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies ASan + UBSan)" OFF)
option(VSEP_BUILD_PYTHON "Build the Python module (build/python/vsep*.so; pybind11)" ON)
set(VSEP_ROS "AUTO" CACHE STRING
    "ROS 1 parts (vsep replay, vsep run --record-bag, the vsep_ros node): AUTO (when Debian's ROS 1 packages are installed), ON, OFF")
set_property(CACHE VSEP_ROS PROPERTY STRINGS AUTO ON OFF)
if(VSEP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VSEP_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # The fuzz build holds the libraries and the fuzz targets only.
  set(VSEP_SANITIZE ON CACHE BOOL "" FORCE)
  set(VSEP_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(VSEP_BUILD_BENCH OFF CACHE BOOL "" FORCE)
endif()
if(VSEP_SANITIZE OR VSEP_TSAN)
  # An instrumented module does not load into an uninstrumented interpreter.
  set(VSEP_BUILD_PYTHON OFF CACHE BOOL "" FORCE)
endif()
# The static libraries are linked into the Python module, a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(VsepWarnings)

# For every target built here (libraries, tools, tests, benchmarks; not passed on to the
# consumers of the installed libraries):
# - no errno from the math functions: std::sqrt compiles to the instruction alone, without the
#   branch to the library call that sets errno for a negative argument (no value changes, and
#   nothing here reads errno after a math function);
# - no contraction of a * b + c into an FMA (GCC's default in C++ is -ffp-contract=fast): on a
#   build for a CPU with FMA (-march=native, x86-64-v3) the results then stay those of the
#   baseline build bit for bit, and the AVX2 paths chosen at run time (Tree::nearest,
#   Frustum::may_intersect_balls) give the same answers as the SSE2 and scalar ones. The
#   baseline x86-64 build has no FMA, so this changes nothing there.
add_compile_options(-fno-math-errno -ffp-contract=off)

if(VSEP_SANITIZE AND VSEP_TSAN)
  message(FATAL_ERROR "VSEP_SANITIZE and VSEP_TSAN cannot be combined")
endif()
if(VSEP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  if(VSEP_FUZZ)
    # Coverage for libFuzzer in every vsep object; the targets link -fsanitize=fuzzer.
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
if(VSEP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Dependencies: all from Debian 12 packages (scripts/install-deps.sh), imported targets only.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb)
find_package(VsepOpenCV REQUIRED)
find_package(tsl-robin-map REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(CLI11 REQUIRED)

# The layers, each after the ones it uses: dependencies point one way,
# io -> sim -> engine -> kernels.
add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(engine/sim)
add_subdirectory(io)
include(VsepRos1)  # sets VSEP_WITH_ROS1
if(VSEP_WITH_ROS1)
  add_subdirectory(ros)
else()
  target_sources(vsep PRIVATE io/app/cmd_replay_unavailable.cpp)
endif()
if(VSEP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(VSEP_BUILD_TESTS OR VSEP_BUILD_BENCH)
  # OctoMap is the tests' and benchmarks' reference and baseline (tests/support); the CLI's
  # OctoMap files (io/, vsep_octomap_io) find it there too.
  find_package(octomap REQUIRED)
  add_subdirectory(tests/support)
endif()

if(VSEP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(VSEP_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

if(VSEP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# ---- Installed CMake package: find_package(vsep) ----------------------------------------
include(CMakePackageConfigHelpers)
install(EXPORT vsepTargets
        NAMESPACE vsep::
        FILE vsepTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vsep)
configure_package_config_file(cmake/vsepConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vsepConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vsep)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vsepConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vsepConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/vsepConfigVersion.cmake
              cmake/FindVsepOpenCV.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vsep)
