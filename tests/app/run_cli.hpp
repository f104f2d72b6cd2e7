#pragma once
// Runs the real rigtwin binary as a child process (fork/exec, no shell), capturing stdout and
// stderr, for the CLI tests. RIGTWIN_BINARY is the built executable's path.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace rigtwin::test {

struct CliResult {
  int exit_code = -1;  ///< exit status, or 128 + signal
  std::string out;
  std::string err;
};

inline std::string slurp_fd(int fd) {
  std::string s;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) s.append(buf, static_cast<std::size_t>(n));
  return s;
}

/// Starts `rigtwin args...` without waiting (fork/exec, no shell). `in_child` runs in the child
/// before exec (a working directory, resource limits, signal dispositions); stdout and stderr go
/// to the given files, or /dev/null.
inline pid_t spawn_rigtwin(const std::vector<std::string>& args, const std::function<void()>& in_child = {},
                           const std::string& out_file = "/dev/null", const std::string& err_file = "/dev/null") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    if (in_child) in_child();
    std::vector<std::string> copy = args;
    std::string bin = RIGTWIN_BINARY;
    std::vector<char*> argv{bin.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Waits for `pid`; its exit status, or 128 + the signal that ended it.
inline int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Runs `rigtwin args...` in `cwd` (default: current directory).
inline CliResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& cwd = {}) {
  char out_tpl[] = "/tmp/rigtwin-cli-out-XXXXXX";
  char err_tpl[] = "/tmp/rigtwin-cli-err-XXXXXX";
  const int out_fd = ::mkstemp(out_tpl);
  const int err_fd = ::mkstemp(err_tpl);
  CliResult r;
  const pid_t pid = spawn_rigtwin(
      args, [&cwd] { if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126); }, out_tpl, err_tpl);
  r.exit_code = wait_exit(pid);
  r.out = slurp_fd(out_fd);
  r.err = slurp_fd(err_fd);
  ::close(out_fd);
  ::close(err_fd);
  ::unlink(out_tpl);
  ::unlink(err_tpl);
  return r;
}

/// `a` with `b` appended: a command line and some more flags.
inline std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// A fresh temporary directory removed at scope exit.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tpl[] = "/tmp/rigtwin-test-XXXXXX";
    path = ::mkdtemp(tpl);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

}  // namespace rigtwin::test
