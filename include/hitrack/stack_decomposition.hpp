#pragma once
// Deprecated path, kept so that code written against hitrack 0.1 still builds:
// the control layer's headers live in hitrack/control/, beside src/control/.
// Include <hitrack/control/stack_decomposition.hpp> instead; this header will be removed.
#ifndef HITRACK_NO_DEPRECATED_HEADER_WARNINGS
#pragma GCC warning \
    "hitrack/stack_decomposition.hpp is deprecated: include hitrack/control/stack_decomposition.hpp"
#endif
#include "hitrack/control/stack_decomposition.hpp"
