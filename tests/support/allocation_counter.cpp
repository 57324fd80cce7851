#include "tests/support/allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#include "tests/support/sanitizer_allocator.hpp"

#if !CNCFNN_SANITIZER_OWNS_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}
#endif

namespace {
std::atomic<bool> g_armed{false};
std::atomic<std::uint64_t> g_count{0};
inline void note() noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if CNCFNN_SANITIZER_OWNS_MALLOC
// ASan and TSan own malloc and operator new: a replacement here would hand
// their blocks to glibc's free. Their allocator reports every allocation
// (malloc, calloc, realloc, new, aligned forms) to this hook instead.
namespace {
void on_malloc(const volatile void*, std::size_t) { note(); }
void on_free(const volatile void*) {}
[[maybe_unused]] const int g_hooks = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#else
extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) {
  note();
  if (void* p = __libc_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
#endif

namespace cncfnn::test {

void arm_allocation_counter() noexcept {
  g_count.store(0);
  g_armed.store(true);
}

std::uint64_t disarm_allocation_counter() noexcept {
  g_armed.store(false);
  return g_count.load();
}

}  // namespace cncfnn::test
