#pragma once
// Counts every heap allocation of the process: malloc and friends (which Eigen
// uses) and operator new are replaced by versions that count while
// `g_counting` is set, then forward to glibc. Include this header from exactly
// one source file of a test executable (each tests/test_*.cpp is one).

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* __libc_memalign(std::size_t, std::size_t);
extern "C" void __libc_free(void*);

extern "C" void* malloc(std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }
extern "C" int posix_memalign(void** out, std::size_t align, std::size_t n) {
  if (g_counting) ++g_allocations;
  *out = __libc_memalign(align, n);
  return *out ? 0 : ENOMEM;
}
extern "C" void* aligned_alloc(std::size_t align, std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(align, n);
}

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
