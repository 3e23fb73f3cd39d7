#pragma once
// Deprecated path, kept so that code written against hitrack 0.1 still builds:
// this tooling header moved to hitrack/tools/ with the hitrack_tools library.
// Include <hitrack/tools/model_check.hpp> instead; this header will be removed.
#ifndef HITRACK_NO_DEPRECATED_HEADER_WARNINGS
#pragma GCC warning \
    "hitrack/io/model_check.hpp is deprecated: include hitrack/tools/model_check.hpp"
#endif
#include "hitrack/tools/model_check.hpp"
