#pragma once
// Runs the built `mesoshock` client with a command line and captures its stdout and exit
// status (shared by the CLI tests; MESOSHOCK_BINARY_DIR is set by tests/CMakeLists.txt).
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace mesoshock::test {

struct Output {
  int status = -1;
  std::string out;
};

// `stderr_to` is where the client's stderr goes (a shell redirection target).
inline Output run(const std::string& args, const std::string& stderr_to = "/dev/null") {
  const std::string cmd =
      std::string(MESOSHOCK_BINARY_DIR) + "/client/mesoshock " + args + " 2>" + stderr_to;
  Output o;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) o.out.append(buf.data(), n);
  const int st = pclose(p);
  o.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

}  // namespace mesoshock::test
