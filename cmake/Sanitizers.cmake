# Sanitizer builds: CNCFNN_SANITIZE=address,undefined (or thread) instruments
# every target, compile and link alike. Any report aborts the program
# (-fno-sanitize-recover=all), so a test that trips a sanitizer fails.
# Debug builds also turn on libstdc++'s assertions (std::clamp with lo > hi,
# operator[] out of range, ...), which the sanitizers do not see.
set(CNCFNN_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined or thread (empty: none)")

if(CNCFNN_SANITIZE)
  if(CNCFNN_SANITIZE MATCHES "thread" AND CNCFNN_SANITIZE MATCHES "address|leak|memory")
    message(FATAL_ERROR "CNCFNN_SANITIZE=${CNCFNN_SANITIZE}: thread cannot be combined with address, leak or memory")
  endif()
  add_compile_options(-fsanitize=${CNCFNN_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  if(CNCFNN_SANITIZE MATCHES "thread" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC warns (-Wtsan) that TSan does not model std::atomic_thread_fence, which
    # moodycamel's SPSC queue (daemon/spsc_channel.hpp) uses; with -Werror that
    # stopped the build. The warning stays visible; a race TSan then reports in
    # the queue would be judged against the fences by hand.
    add_compile_options(-Wno-error=tsan)
  endif()
  add_link_options(-fsanitize=${CNCFNN_SANITIZE})
endif()

add_compile_definitions($<$<CONFIG:Debug>:_GLIBCXX_ASSERTIONS>)

# cncfnn_sanitizer_active(OUT NAME): OUT is TRUE when sanitizer NAME
# (address, undefined, thread) is in CNCFNN_SANITIZE.
function(cncfnn_sanitizer_active out name)
  string(REPLACE "," ";" list "${CNCFNN_SANITIZE}")
  if(name IN_LIST list)
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()
