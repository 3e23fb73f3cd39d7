#pragma once
// What `hitrack run` and `hitrack demo` share: locating the data folder
// (scenarios/, scripts/), progress on stderr, and the one-paragraph result.

#include <filesystem>
#include <optional>
#include <string>

#include "hitrack/tools/run_output.hpp"

namespace hitrack::cli {

/// The first of $HITRACK_DATA, the source tree (HITRACK_SOURCE_DIR) and the
/// install prefix (HITRACK_DATA_DIR) that contains `relative_file`; nullopt
/// if none does, with `tried` listing the candidates.
std::optional<std::filesystem::path> find_data_directory(const std::string& relative_file,
                                                         std::string* tried = nullptr);

/// The folder with the replay page's template and viewer (replay_page.hpp):
/// the first of $HITRACK_WEB, the build tree's web/ (HITRACK_WEB_BUILD_DIR)
/// and the install prefix's share/hitrack/web that holds both files; nullopt
/// if none does, with `problem` saying where it looked.
std::optional<std::filesystem::path> find_web_directory(std::string* problem = nullptr);
/// Prints "<label>: 42% (t = 2.3 s)" lines on stderr once a run has taken
/// more than a few seconds of wall-clock time.
ProgressCallback progress_printer(const std::string& label, double duration);

/// "fig4d (hierarchical, law decoupled, ...): completed ...; task 'ee' ..."
std::string describe_result(const RunOutputResult& result);

}  // namespace hitrack::cli
