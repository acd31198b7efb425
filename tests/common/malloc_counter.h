#pragma once
/// @file
/// Counts every malloc, calloc and realloc of the process while
/// `g_malloc_counting` is set, C libraries' included: SUNDIALS allocates
/// with malloc, which a counting operator new (allocation_counter.h) does
/// not see. The executable's definitions interpose on glibc's for every
/// shared library, and forward to glibc's own entry points. Include it in
/// exactly one translation unit of a test executable.
///
/// Under AddressSanitizer (scripts/sanitize) the sanitizer owns malloc:
/// kMallocCounted is false there and nothing is replaced.

#include <atomic>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
#define ARMGUARD_MALLOC_COUNTED 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ARMGUARD_MALLOC_COUNTED 0
#endif
#endif
#ifndef ARMGUARD_MALLOC_COUNTED
#define ARMGUARD_MALLOC_COUNTED 1
#endif

inline constexpr bool kMallocCounted = ARMGUARD_MALLOC_COUNTED == 1;
inline std::atomic<bool> g_malloc_counting{false};
inline std::atomic<long> g_mallocs{0};

#if ARMGUARD_MALLOC_COUNTED
extern "C" {
// glibc's allocator under its exported internal names (glibc 2.36 has them).
void* __libc_malloc(std::size_t size);                     // NOLINT(bugprone-reserved-identifier)
void* __libc_calloc(std::size_t count, std::size_t size);  // NOLINT(bugprone-reserved-identifier)
void* __libc_realloc(void* p, std::size_t size);           // NOLINT(bugprone-reserved-identifier)

void* malloc(std::size_t size) noexcept {
  if (g_malloc_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  if (g_malloc_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  if (g_malloc_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
  return __libc_realloc(p, size);
}
}
#endif
