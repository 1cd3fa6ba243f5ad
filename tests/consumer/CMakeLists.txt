# A tiny project that uses an installed vsep through find_package(vsep) as flight software
# would: it links vsep::engine only, no simulator. CI builds it against `cmake --install` of
# the build tree (tests/consumer/run_consumer_test.cmake, ctest label "package").
cmake_minimum_required(VERSION 3.22)
project(vsep_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vsep 0.1 REQUIRED)

add_executable(vsep_consumer main.cpp)
target_link_libraries(vsep_consumer PRIVATE vsep::engine)
target_compile_options(vsep_consumer PRIVATE -Wall -Wextra -Wshadow -Wconversion -Werror)
