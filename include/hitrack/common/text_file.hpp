#pragma once
// Reading a whole file into memory: the URDF, scenario and manifest loaders all
// parse text that is small enough to hold at once. Setup code only.

#include <stdexcept>
#include <string>

namespace hitrack {

/// Thrown by read_text_file: what() is "<path>: cannot open <what> (<reason>)",
/// `reason()` is the operating system's text for errno alone (or "not a
/// regular file"), for callers that word the message themselves.
class TextFileError : public std::runtime_error {
 public:
  TextFileError(std::string path, const std::string& what, std::string reason);
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string path_, reason_;
};

/// The bytes of the file at `path`; throws TextFileError if it cannot be opened
/// or is not a regular file (a device such as /dev/zero, a FIFO or a folder:
/// reading one would not end, block or mean nothing), `what` naming the file's
/// role in the message ("the URDF file").
std::string read_text_file(const std::string& path, const std::string& what = "the file");

}  // namespace hitrack
