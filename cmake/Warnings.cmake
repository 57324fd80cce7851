# Project-wide warnings; CNCFNN_WERROR (ON in CI) turns them into errors.
option(CNCFNN_WERROR "Treat compiler warnings as errors" OFF)

function(cncfnn_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(CNCFNN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
