#include "hitrack/common/text_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

namespace hitrack {

TextFileError::TextFileError(std::string path, const std::string& what, std::string reason)
    : std::runtime_error(path + ": cannot open " + what + " (" + reason + ")"),
      path_(std::move(path)),
      reason_(std::move(reason)) {}

std::string read_text_file(const std::string& path, const std::string& what) {
  // a device, a FIFO or a folder is no text file: reading /dev/zero or a pipe
  // would never end (or block), and a folder "opens" on some systems
  struct stat status;
  if (::stat(path.c_str(), &status) == 0 && !S_ISREG(status.st_mode))
    throw TextFileError(path, what, "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;  // before anything else can overwrite it
    throw TextFileError(path, what, err ? std::strerror(err) : "unknown error");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace hitrack
