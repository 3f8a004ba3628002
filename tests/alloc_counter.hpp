// Heap allocations of the test binary, counted while a CountAllocations guard is alive. The
// counters, the replaced global operator new/delete and the malloc-family wrappers are defined in
// tests/model/test_allocation.cpp.
//
// Eigen's dynamic-size matrices allocate with malloc, not operator new, so a counter of operator
// new alone does not see an Eigen temporary. Outside sanitizer builds the binary therefore also
// wraps malloc, calloc, realloc, aligned_alloc, posix_memalign and memalign (forwarding to
// glibc's __libc_* entry points). Sanitizer runtimes own malloc themselves: there only operator
// new is counted (kCountsMalloc == false). GCC says which sanitizer is on by __SANITIZE_ADDRESS__
// and __SANITIZE_THREAD__ (GCC 12 has no __has_feature); missing the latter, a g++ TSan build
// wrapped malloc and crashed at start-up: TSan's initialization calls calloc (through dlsym)
// before its shadow memory exists, and the wrapper's instrumented atomic load wrote to it.
#pragma once

#include <atomic>
#include <cstdlib>  // defines __GLIBC__ on glibc systems

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define COTRANS_TEST_COUNTS_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || \
    __has_feature(thread_sanitizer)
#define COTRANS_TEST_COUNTS_MALLOC 0
#endif
#endif
#if !defined(COTRANS_TEST_COUNTS_MALLOC) && defined(__GLIBC__)
#define COTRANS_TEST_COUNTS_MALLOC 1
#elif !defined(COTRANS_TEST_COUNTS_MALLOC)
#define COTRANS_TEST_COUNTS_MALLOC 0
#endif

namespace cotrans::test {

extern std::atomic<bool> g_counting;
extern std::atomic<long> g_allocations;      ///< every heap allocation (new and malloc family)
extern std::atomic<long> g_new_allocations;  ///< those through global operator new

/// malloc and its relatives are counted too (not only operator new).
inline constexpr bool kCountsMalloc = COTRANS_TEST_COUNTS_MALLOC != 0;

/// Counts heap allocations from construction to destruction (not nestable).
class CountAllocations {
 public:
  CountAllocations() {
    g_allocations = 0;
    g_new_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() { g_counting = false; }
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  /// every heap allocation since construction
  long count() const { return g_allocations.load(); }
  /// only those through operator new (std containers, std::string, make_unique, ...)
  long newCount() const { return g_new_allocations.load(); }
};

}  // namespace cotrans::test
