# CNCFNN_FUZZ=ON (clang only): coverage instrumentation for libFuzzer on every
# target, and the harnesses of fuzz/. Use a build directory of its own
# (scripts/fuzz.sh configures build-fuzz), beside the normal gcc build.
option(CNCFNN_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang)" OFF)

if(CNCFNN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CNCFNN_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  # libstdc++ bounds checks (operator[], front(), std::clamp order) turn silent
  # out-of-range reads into findings.
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
endif()
