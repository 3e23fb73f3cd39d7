#pragma once
// Running the `hitrack` command-line tool from a test: its exit code and what
// it printed, through files in a folder of the test's own.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace hitrack::test {

struct CliResult {
  int code = -1;
  std::string out, err;
};

/// `p` quoted for the shell (the test folders hold no quote).
inline std::string shell_word(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

/// Runs `HITRACK_CLI args` in `cwd` (default: the current folder) with the
/// environment assignments `env` (e.g. "HITRACK_DATA=..."), its output in
/// `scratch`/stdout.txt and stderr.txt.
inline CliResult run_cli(const std::filesystem::path& scratch, const std::string& args,
                         const std::string& env = "", const std::filesystem::path& cwd = {}) {
  const std::filesystem::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string command = (cwd.empty() ? "" : "cd " + shell_word(cwd) + " && ") +
                              (env.empty() ? "" : "env " + env + " ") + shell_word(HITRACK_CLI) +
                              " " + args + " >" + shell_word(out) + " 2>" + shell_word(err);
  const int status = std::system(command.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out.string());
  r.err = read_file(err.string());
  return r;
}

}  // namespace hitrack::test
