#include "hitrack/common/assert.hpp"

#include <cstdio>
#include <cstdlib>

namespace hitrack::detail {

void check_failed(const char* condition, const char* file, int line) noexcept {
  // stdio, not iostream: nothing here allocates, so the report also gets out
  // of a step that has run out of memory or is under an allocation guard
  std::fprintf(stderr, "hitrack: internal check failed: %s at %s:%d\n", condition, file, line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace hitrack::detail
