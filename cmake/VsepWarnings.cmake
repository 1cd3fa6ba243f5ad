# Warnings for vsep's own targets. Applied PRIVATE so consumers never inherit them.
option(VSEP_WERROR "Treat warnings as errors (CI turns this on)" OFF)

function(vsep_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wconversion)
  if(VSEP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
