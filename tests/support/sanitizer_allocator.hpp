#pragma once
// CNCFNN_SANITIZER_OWNS_MALLOC: 1 when ASan or TSan replaces the allocator
// (gcc's __SANITIZE_* macros, clang's __has_feature). Allocation counters then
// count through the sanitizer's malloc hooks instead of replacing malloc.

#include <cstddef>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CNCFNN_SANITIZER_OWNS_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define CNCFNN_SANITIZER_OWNS_MALLOC 1
#endif
#endif
#ifndef CNCFNN_SANITIZER_OWNS_MALLOC
#define CNCFNN_SANITIZER_OWNS_MALLOC 0
#endif

#if CNCFNN_SANITIZER_OWNS_MALLOC
// sanitizer/allocator_interface.h (not shipped with gcc 12); both runtimes export it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif
