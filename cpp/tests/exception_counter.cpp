// Interposes __cxa_allocate_exception and __cxa_throw (see exception_counter.hpp). This file
// holds no throw expression of its own: the compiler declares __cxa_throw implicitly (with a
// std::type_info* argument) in a file that throws, which would clash with the declaration below.
#include "exception_counter.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace {

using AllocateFn = void* (*)(std::size_t);
using ThrowFn = void (*)(void*, void*, void (*)(void*));

std::atomic<std::size_t> g_allocated{0}, g_thrown{0};

// The next definitions after this executable's: libstdc++'s (or, in a sanitizer build, the
// sanitizer runtime's wrappers, which call libstdc++'s in turn).
template <typename Fn>
Fn next_definition(const char* name) {
  void* f = dlsym(RTLD_NEXT, name);
  if (!f) {
    std::fprintf(stderr, "exception_counter: %s not found after the executable\n", name);
    std::abort();
  }
  return reinterpret_cast<Fn>(f);
}

// Resolved during static initialisation, so that a first throw inside a measured call does not
// also show up as dlsym's own allocation.
AllocateFn g_real_allocate = next_definition<AllocateFn>("__cxa_allocate_exception");
ThrowFn g_real_throw = next_definition<ThrowFn>("__cxa_throw");

}  // namespace

std::size_t cdpr_test::exceptions_allocated() { return g_allocated.load(); }
std::size_t cdpr_test::exceptions_thrown() { return g_thrown.load(); }

extern "C" {

void* __cxa_allocate_exception(std::size_t size) noexcept {
  ++g_allocated;
  // A throw during another file's static initialisation may come before ours.
  if (!g_real_allocate) g_real_allocate = next_definition<AllocateFn>("__cxa_allocate_exception");
  return g_real_allocate(size);
}

// The ABI's signature, with void* for the std::type_info* (see the top of the file).
[[noreturn]] void __cxa_throw(void* object, void* type, void (*destructor)(void*)) {
  ++g_thrown;
  if (!g_real_throw) g_real_throw = next_definition<ThrowFn>("__cxa_throw");
  g_real_throw(object, type, destructor);
  __builtin_unreachable();
}

}  // extern "C"
