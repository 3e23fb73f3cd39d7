#pragma once
// Internal invariants, in two strengths (after drake/common/drake_assert.h):
//
//   HITRACK_DEMAND(condition)  always checked. For setup code and for
//                              conditions whose failure would corrupt memory.
//   HITRACK_ASSERT(condition)  checked in builds without NDEBUG (Debug, the
//                              sanitizer build), compiled out in Release. May
//                              stand on the real-time path: a passing check
//                              costs a comparison and allocates nothing.
//
// Both are for bugs in hitrack itself, not for bad input: a user's wrong sizes,
// non-finite numbers or unreadable files get an exception at setup and a status
// in the control step. A failed check prints the condition and where it stands
// on stderr and aborts (no exception: the step promises not to throw, and an
// invariant that does not hold leaves nothing sound to continue from).

namespace hitrack::detail {
/// Prints "hitrack: internal check failed: CONDITION at FILE:LINE" on stderr
/// and aborts (std::abort()); stdio only, so it also works under an allocation
/// guard.
/// @param condition  the failed condition's text.
/// @param file       the source file.
/// @param line       the source line.
[[noreturn]] void check_failed(const char* condition, const char* file, int line) noexcept;
}  // namespace hitrack::detail

#define HITRACK_DEMAND(condition)                                                      \
  do {                                                                                 \
    if (!(condition)) ::hitrack::detail::check_failed(#condition, __FILE__, __LINE__); \
  } while (false)

#ifdef NDEBUG
// Not evaluated, but still compiled, so that the condition cannot rot.
#define HITRACK_ASSERT(condition) \
  do {                            \
    if (false && (condition)) {   \
    }                             \
  } while (false)
#else
#define HITRACK_ASSERT(condition) HITRACK_DEMAND(condition)
#endif
