#pragma once
// Deprecated path, kept so that code written against hitrack 0.1 still builds:
// the control layer's headers live in hitrack/control/, beside src/control/.
// Include <hitrack/control/tracking_law.hpp> instead; this header will be removed.
#ifndef HITRACK_NO_DEPRECATED_HEADER_WARNINGS
#pragma GCC warning \
    "hitrack/tracking_law.hpp is deprecated: include hitrack/control/tracking_law.hpp"
#endif
#include "hitrack/control/tracking_law.hpp"
