// The allocation counter of alloc_counter.hpp for a sanitizer build (CDPR_SANITIZE): there,
// alloc_counter.cpp cannot be used, because its malloc (which forwards to glibc's __libc_malloc)
// would take the place of AddressSanitizer's own malloc, and ASan then aborts at start-up or
// reports every free() of such a block. ASan's allocator instead calls a hook on every
// allocation it makes (malloc, calloc, realloc, aligned forms and operator new alike), and that
// hook does the counting here. CMakeLists.txt compiles this file instead of alloc_counter.cpp
// when CDPR_SANITIZE is ON.
#include <atomic>
#include <cstddef>

#include "alloc_counter.hpp"

// GCC says -fsanitize=address by __SANITIZE_ADDRESS__, Clang by __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define CDPR_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CDPR_TEST_ASAN 1
#endif
#endif
#if !defined(CDPR_TEST_ASAN)
#error "alloc_counter_sanitizer.cpp is for builds with -fsanitize=address (CDPR_SANITIZE=ON)"
#endif

// Declared here because GCC 12 ships the runtime's entry point but not its header
// (sanitizer/allocator_interface.h). At most a few hooks can be installed; returns non-zero on
// success.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {

std::atomic<std::size_t> g_allocations{0};

void on_allocation(const volatile void*, std::size_t) { g_allocations.fetch_add(1, std::memory_order_relaxed); }
void on_free(const volatile void*) {}

// Installed during static initialisation, before main() and before any test case runs.
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_allocation, on_free);

}  // namespace

std::size_t cdpr_test::allocation_count() {
  // A counter that silently counts nothing would let every allocation check pass: refuse.
  if (!g_hooks_installed) __builtin_trap();
  return g_allocations.load();
}
