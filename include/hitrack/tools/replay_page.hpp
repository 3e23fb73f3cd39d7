#pragma once
// The self-contained 3D replay page of a run (docs/replay.md): replay.html,
// made of the page template web/replay.html.in, the bundled viewer (three.js,
// urdf-loader; built with esbuild into viewer.js) and the run's replay.json,
// all inlined so that the file opens from the file system with no server and
// no network.
#include <filesystem>
#include <optional>
#include <string>

namespace hitrack {

/// The file names a web folder holds.
inline constexpr const char* kReplayTemplate = "replay.html.in";
inline constexpr const char* kReplayViewer = "viewer.js";

/// Writes `run_directory`/replay.html from its replay.json and the template
/// and viewer of `web_directory` (the file appears complete or not at all).
/// @param run_directory  a run folder with replay.json.
/// @param web_directory  a folder with replay.html.in and viewer.js.
/// @return the page's path.
/// @throws std::runtime_error naming the file that is missing or unreadable,
///         or a template without its two placeholders.
/// @setup
std::filesystem::path write_replay_page(const std::filesystem::path& run_directory,
                                        const std::filesystem::path& web_directory);

/// The page text: the template with its two placeholders (`HITRACK_REPLAY_JSON`
/// and `HITRACK_VIEWER_JS`, each between two at signs) replaced, each once and
/// both found in the template itself; every '<' of the JSON is written as the
/// JSON escape of U+003C, so that no text inside it can close or change the
/// script element.
/// @param page_template  the template (web/replay.html.in).
/// @param replay_json    the run's replay.json.
/// @param viewer_js      the bundled viewer.
/// @throws std::runtime_error if a placeholder is missing, or the viewer
///         contains a closing script tag.
std::string replay_page_text(const std::string& page_template, const std::string& replay_json,
                             const std::string& viewer_js);

}  // namespace hitrack
