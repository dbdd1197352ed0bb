// Counts the C++ exceptions the test program creates and throws, by interposing the C++ ABI's
// __cxa_allocate_exception and __cxa_throw (exception_counter.cpp): every `throw` expression,
// in the core, in Eigen or inside libstdc++ (std::vector::at, std::stoi, ...), goes through
// them, so a throw that is caught again inside a solve is counted as well. Link
// exception_counter.cpp into the executable (it defines the two functions there, which then
// take precedence over libstdc++'s; the originals are found with dlsym(RTLD_NEXT)).
#pragma once
#include <cstddef>

namespace cdpr_test {

std::size_t exceptions_allocated();  // __cxa_allocate_exception calls (exception objects made)
std::size_t exceptions_thrown();     // __cxa_throw calls

// Exceptions thrown while this object is alive (and exception objects allocated).
class ExceptionScope {
 public:
  ExceptionScope() : thrown_(exceptions_thrown()), allocated_(exceptions_allocated()) {}
  std::size_t thrown() const { return exceptions_thrown() - thrown_; }
  std::size_t allocated() const { return exceptions_allocated() - allocated_; }

 private:
  std::size_t thrown_, allocated_;
};

}  // namespace cdpr_test
