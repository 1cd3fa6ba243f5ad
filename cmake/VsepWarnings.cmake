# Warnings for vsep's own targets. Applied PRIVATE so consumers never inherit them.
option(VSEP_WERROR "Treat warnings as errors (CI turns this on)" OFF)

function(vsep_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wconversion)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # clang's -Wconversion also warns on sign changes; GCC's (the project's compiler) does not
    # in C++. The clang build (the fuzz targets) checks what the GCC build checks.
    # A capture that one `if constexpr` branch does not use is not a defect.
    target_compile_options(${target} PRIVATE -Wno-sign-conversion -Wno-unused-lambda-capture)
  endif()
  if(VSEP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
    # g++ 12 at -O3 reports std::string members of a default-constructed MissionConfig
    # temporary as "may be used uninitialized" once EngineConfig's members are initialised by
    # function calls (default_planner()): one of that compiler's known false positives of
    # -Wmaybe-uninitialized through inlined std::string code. It stays a warning, not an error.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized)
    endif()
  endif()
endfunction()
