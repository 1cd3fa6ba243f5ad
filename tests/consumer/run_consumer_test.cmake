# ctest driver (label "package"): install the build tree into a temporary prefix, check that
# the flight libraries' headers hold no simulator header, configure and build tests/consumer
# against it with find_package(vsep), and run the consumer.
# Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR, GENERATOR, BUILD_TYPE.
cmake_minimum_required(VERSION 3.22)
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
set(consumer_build "${WORK_DIR}/build")

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${step} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "consumer test: ${step} ok")
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run("install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}" --config ${BUILD_TYPE})

# Flight software gets no simulator: the headers of vsep::engine and vsep::kernels hold no
# simulator header (by name: those of engine/sim/include/vsep/sim) and include none.
file(GLOB sim_headers RELATIVE "${SOURCE_DIR}/engine/sim/include/vsep/sim"
     "${SOURCE_DIR}/engine/sim/include/vsep/sim/*.hpp")
file(GLOB_RECURSE flight_headers RELATIVE "${prefix}/include"
     "${prefix}/include/vsep/engine/*" "${prefix}/include/vsep/kernels/*")
list(APPEND flight_headers "vsep/engine.hpp")
foreach(h IN LISTS flight_headers)
  get_filename_component(name "${h}" NAME)
  if(name IN_LIST sim_headers OR h MATCHES "(^|/)sim/")
    message(FATAL_ERROR "consumer test: simulator header installed with the flight libraries: ${h}")
  endif()
  file(STRINGS "${prefix}/include/${h}" sim_includes REGEX "#include [<\"]vsep/sim/")
  if(sim_includes)
    message(FATAL_ERROR "consumer test: ${h} includes a simulator header: ${sim_includes}")
  endif()
endforeach()
if(NOT EXISTS "${prefix}/include/vsep/engine.hpp" OR NOT EXISTS "${prefix}/include/vsep/sim/world.hpp")
  message(FATAL_ERROR "consumer test: the installed headers are not where expected")
endif()
# The Python module, when built: importable from the prefix's site directory.
if(PYTHON AND PYTHON_SITE)
  run("import the installed Python module" ${CMAKE_COMMAND} -E env "PYTHONPATH=${prefix}/${PYTHON_SITE}"
      ${PYTHON} -c "import vsep, sys; assert vsep.__file__.startswith(sys.argv[1]), vsep.__file__; print(vsep.load_map(sys.argv[2]).counts())"
      "${prefix}" "${SOURCE_DIR}/data/maps/box_room_half.vsepmap")
endif()
message(STATUS "consumer test: no simulator header among the flight libraries' headers ok")
run("configure" ${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/consumer" -B "${consumer_build}" -G "${GENERATOR}"
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE} "-DCMAKE_PREFIX_PATH=${prefix}")
run("build" ${CMAKE_COMMAND} --build "${consumer_build}" --config ${BUILD_TYPE})
run("run" "${consumer_build}/vsep_consumer")
message(STATUS "${last_output}")
file(REMOVE_RECURSE "${WORK_DIR}")
