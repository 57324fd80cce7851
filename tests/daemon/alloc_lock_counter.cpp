#include "tests/daemon/alloc_lock_counter.hpp"

#include <dlfcn.h>
#include <pthread.h>
#include <semaphore.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "tests/support/sanitizer_allocator.hpp"

#if !CNCFNN_SANITIZER_OWNS_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
}
#endif

namespace {

std::atomic<std::uint64_t> g_allocs{0};
std::atomic<std::uint64_t> g_locks{0};
thread_local bool t_counting = false;

inline void count_alloc() noexcept {
  if (t_counting) {
    g_allocs.fetch_add(1, std::memory_order_relaxed);
    // Debugging aid: CNCFNN_ABORT_ON_RT_ALLOC=1 stops at the first counted
    // allocation so a debugger shows who made it.
    static const bool abort_on = std::getenv("CNCFNN_ABORT_ON_RT_ALLOC") != nullptr;
    if (abort_on) std::abort();
  }
}
inline void count_lock() noexcept {
  if (t_counting) g_locks.fetch_add(1, std::memory_order_relaxed);
}

template <typename Fn>
Fn next_symbol(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

using MutexFn = int (*)(pthread_mutex_t*);
using RwFn = int (*)(pthread_rwlock_t*);
using SpinFn = int (*)(pthread_spinlock_t*);
using SemFn = int (*)(sem_t*);
using CondFn = int (*)(pthread_cond_t*, pthread_mutex_t*);

// Resolved before main, while nothing counts.
struct RealLocks {
  MutexFn mutex_lock = next_symbol<MutexFn>("pthread_mutex_lock");
  MutexFn mutex_trylock = next_symbol<MutexFn>("pthread_mutex_trylock");
  RwFn rd = next_symbol<RwFn>("pthread_rwlock_rdlock");
  RwFn wr = next_symbol<RwFn>("pthread_rwlock_wrlock");
  SpinFn spin = next_symbol<SpinFn>("pthread_spin_lock");
  SemFn sem = next_symbol<SemFn>("sem_wait");
  CondFn cond = next_symbol<CondFn>("pthread_cond_wait");
};
const RealLocks& real() {
  static const RealLocks r;
  return r;
}
[[maybe_unused]] const RealLocks& g_init = real();

}  // namespace

namespace cncfnn::test {
void set_counting_on_this_thread(bool on) noexcept { t_counting = on; }
std::uint64_t counted_allocations() noexcept { return g_allocs.load(); }
std::uint64_t counted_locks() noexcept { return g_locks.load(); }
void reset_counts() noexcept {
  g_allocs.store(0);
  g_locks.store(0);
}
}  // namespace cncfnn::test

#if CNCFNN_SANITIZER_OWNS_MALLOC
// ASan owns malloc and operator new: a replacement here would hand its blocks
// to glibc's free. Its allocator reports every allocation and free to these
// hooks instead. (Under TSan the lock interposers below would hide every lock
// from it; tests/daemon/CMakeLists.txt does not run these tests there.)
namespace {
void on_malloc(const volatile void*, std::size_t) { count_alloc(); }
void on_free(const volatile void* p) {
  if (p != nullptr) count_alloc();
}
[[maybe_unused]] const int g_hooks = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#endif

extern "C" {

#if !CNCFNN_SANITIZER_OWNS_MALLOC
void* malloc(std::size_t n) {
  count_alloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  count_alloc();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  count_alloc();
  return __libc_realloc(p, n);
}
void free(void* p) {
  if (p != nullptr) count_alloc();
  __libc_free(p);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  count_alloc();
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  count_alloc();
  return __libc_memalign(align, n);
}
#endif

int pthread_mutex_lock(pthread_mutex_t* m) {
  count_lock();
  return real().mutex_lock(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  count_lock();
  return real().mutex_trylock(m);
}
int pthread_rwlock_rdlock(pthread_rwlock_t* l) {
  count_lock();
  return real().rd(l);
}
int pthread_rwlock_wrlock(pthread_rwlock_t* l) {
  count_lock();
  return real().wr(l);
}
int pthread_spin_lock(pthread_spinlock_t* l) {
  count_lock();
  return real().spin(l);
}
int sem_wait(sem_t* s) {
  count_lock();
  return real().sem(s);
}
int pthread_cond_wait(pthread_cond_t* c, pthread_mutex_t* m) {
  count_lock();
  return real().cond(c, m);
}

}  // extern "C"

#if !CNCFNN_SANITIZER_OWNS_MALLOC
// operator new/delete go through malloc/free above (counted there once).
void* operator new(std::size_t n) {
  void* p = malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return malloc(n == 0 ? 1 : n); }
void* operator new(std::size_t n, std::align_val_t a) {
  void* p = nullptr;
  if (posix_memalign(&p, static_cast<std::size_t>(a), n == 0 ? 1 : n) != 0) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, std::size_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t) noexcept { free(p); }
void operator delete(void* p, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { free(p); }
#endif
