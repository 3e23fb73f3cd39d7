#include "hitrack/tools/replay_page.hpp"

#include <fstream>
#include <stdexcept>
#include <system_error>

#include "hitrack/common/text_file.hpp"

namespace hitrack {

namespace fs = std::filesystem;

std::string replay_page_text(const std::string& page_template, const std::string& replay_json,
                             const std::string& viewer_js) {
  const std::string json_mark = "@HITRACK_REPLAY_JSON@", viewer_mark = "@HITRACK_VIEWER_JS@";
  // both places are found in the template itself, so that neither inserted
  // text is searched for the other placeholder
  const size_t json_at = page_template.find(json_mark);
  const size_t viewer_at = page_template.find(viewer_mark);
  if (json_at == std::string::npos || viewer_at == std::string::npos)
    throw std::runtime_error("the replay page template lacks " +
                             (json_at == std::string::npos ? json_mark : viewer_mark));
  // the viewer is inlined in a script element: a "</script" in it would end it
  // (esbuild escapes the ones in string literals)
  for (size_t at = viewer_js.find("</"); at != std::string::npos; at = viewer_js.find("</", at + 1))
    if (viewer_js.compare(at, 8, "</script") == 0 || viewer_js.compare(at, 8, "</SCRIPT") == 0)
      throw std::runtime_error("the replay viewer contains \"</script\": it cannot be inlined");
  std::string json;
  json.reserve(replay_json.size() + replay_json.size() / 16);
  // every '<' (only ever inside a JSON string) as \u003c: no "</script" can
  // close the element and no "<!--" (a URDF comment) can change how the
  // browser parses it
  for (char c : replay_json) {
    if (c == '<')
      json += "\\u003c";
    else
      json += c;
  }
  const bool json_first = json_at < viewer_at;
  const size_t first = json_first ? json_at : viewer_at, second = json_first ? viewer_at : json_at;
  const std::string& first_text = json_first ? json : viewer_js;
  const std::string& second_text = json_first ? viewer_js : json;
  const size_t first_size = (json_first ? json_mark : viewer_mark).size();
  const size_t second_size = (json_first ? viewer_mark : json_mark).size();
  return page_template.substr(0, first) + first_text +
         page_template.substr(first + first_size, second - first - first_size) + second_text +
         page_template.substr(second + second_size);
}

fs::path write_replay_page(const fs::path& run_directory, const fs::path& web_directory) {
  const std::string json =
      read_text_file((run_directory / "replay.json").string(), "the run's replay data");
  const std::string page_template =
      read_text_file((web_directory / kReplayTemplate).string(), "the replay page template");
  const std::string viewer =
      read_text_file((web_directory / kReplayViewer).string(), "the replay viewer bundle");
  const std::string page = replay_page_text(page_template, json, viewer);
  const fs::path target = run_directory / "replay.html";
  const fs::path partial = run_directory / ".replay.html.partial";
  {
    std::ofstream out(partial, std::ios::binary);
    out << page;
    if (!out) throw std::runtime_error("cannot write " + partial.string());
  }
  std::error_code ec;
  fs::rename(partial, target, ec);
  if (ec) throw std::runtime_error("cannot write " + target.string() + ": " + ec.message());
  return target;
}

}  // namespace hitrack
