#pragma once
// Deprecated path, kept so that code written against hitrack 0.1 still builds:
// this tooling header moved to hitrack/tools/ with the hitrack_tools library.
// Include <hitrack/tools/run_output.hpp> instead; this header will be removed.
#ifndef HITRACK_NO_DEPRECATED_HEADER_WARNINGS
#pragma GCC warning "hitrack/io/run_output.hpp is deprecated: include hitrack/tools/run_output.hpp"
#endif
#include "hitrack/tools/run_output.hpp"
