#pragma once
// What the fuzz targets share: a sandbox folder that relative paths in fuzzed
// text resolve against (copies of the project's robot files, made once per
// process), so that an input naming "../robots/iiwa14.urdf" finds a robot and
// the tree itself is never where fuzzed paths point.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace hitrack::fuzz {

/// <temp>/hitrack_fuzz_<pid>/{scenarios,robots}, with robots/ holding copies
/// of the project's robot files; removed when the process exits normally.
inline const std::filesystem::path& sandbox() {
  namespace fs = std::filesystem;
  struct Sandbox {
    fs::path root;
    Sandbox() : root(fs::temp_directory_path() / ("hitrack_fuzz_" + std::to_string(::getpid()))) {
      fs::create_directories(root / "scenarios");
      fs::create_directories(root / "robots");
      for (const auto& e : fs::directory_iterator(fs::path(HITRACK_SOURCE_DIR) / "robots"))
        fs::copy_file(e.path(), root / "robots" / e.path().filename(),
                      fs::copy_options::overwrite_existing);
    }
    ~Sandbox() {
      std::error_code ec;
      fs::remove_all(root, ec);
    }
  };
  static const Sandbox box;
  return box.root;
}

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace hitrack::fuzz
