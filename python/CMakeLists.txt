# The Python module `vsep` (pybind11): build/python/vsep.*.so, PYTHONPATH=build/python.
# Debian's interpreter, not one earlier on PATH (pyenv and the like), unless one is given.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)
set(VSEP_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")

pybind11_add_module(vsep_python MODULE vsep_module.cpp)
set_target_properties(vsep_python PROPERTIES OUTPUT_NAME vsep
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(vsep_python PRIVATE vsep_run_support vsep::io vsep::sim)
vsep_set_warnings(vsep_python)

# cmake --install: into the interpreter's site directory under the prefix (Debian's scheme
# names it local/lib/python3.X/dist-packages relative to /usr; under a prefix it is
# PREFIX/lib/python3.X/dist-packages, which Debian's python3 searches for /usr/local).
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
          "import sysconfig; p = sysconfig.get_path('platlib', vars={'platbase': '', 'base': ''}).lstrip('/'); print(p[6:] if p.startswith('local/') else p)"
  OUTPUT_VARIABLE VSEP_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
set(VSEP_PYTHON_SITE ${VSEP_PYTHON_SITE} CACHE INTERNAL "the module's directory under the prefix")
install(TARGETS vsep_python LIBRARY DESTINATION ${VSEP_PYTHON_SITE})
