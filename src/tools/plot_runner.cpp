#include "hitrack/tools/plot_runner.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace hitrack {

ProcessResult run_process(const std::vector<std::string>& argv) {
  ProcessResult result;
  if (argv.empty()) return result;
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) {
    result.output = std::string("cannot create a pipe: ") + std::strerror(errno);
    return result;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    result.output = std::string("cannot start a process: ") + std::strerror(errno);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    return result;
  }
  if (pid == 0) {
    // child: stdout and stderr into the pipe, stdin from /dev/null
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    const std::string message = "cannot run '" + argv[0] + "': " + std::strerror(errno) + "\n";
    const ssize_t ignored = ::write(STDERR_FILENO, message.data(), message.size());
    (void)ignored;
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  char buffer[4096];
  for (;;) {
    const ssize_t got = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (got > 0) {
      result.output.append(buffer, static_cast<size_t>(got));
    } else if (got < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::optional<std::string> find_matplotlib_python(std::string* report) {
  std::vector<std::string> candidates;
  std::string tried;
  if (const char* env = std::getenv("HITRACK_PYTHON"); env && *env) candidates.push_back(env);
  candidates.push_back("/usr/bin/python3");
  candidates.push_back("python3");
  for (const std::string& python : candidates) {
    const ProcessResult r =
        run_process({python, "-c", "import matplotlib; matplotlib.use('Agg'); import numpy"});
    if (r.exit_code == 0) return python;
    tried += (tried.empty() ? "" : ", ") + python;
  }
  if (report)
    *report = "no Python interpreter that can import matplotlib and numpy was found (tried " +
              tried +
              "); install them with 'sudo apt-get install python3-matplotlib python3-numpy' or "
              "set HITRACK_PYTHON to an interpreter that has them";
  return std::nullopt;
}

ProcessResult run_plot_script(const std::string& python, const std::string& script,
                              const std::string& run_directory) {
  return run_process({python, script, run_directory});
}

}  // namespace hitrack
