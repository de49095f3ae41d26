#pragma once
// Running Slurm's commands (sbatch, squeue, scontrol, scancel, sacct) from the server: a child
// process started with posix_spawnp (safe beside the server's threads), its stdout and stderr
// captured, killed when it outlives its timeout.
#include <chrono>
#include <string>
#include <vector>

namespace mesoshock::service {

struct CommandResult {
  bool started = false;  // false: the program could not be run (not on PATH); error says why
  int exit_code = -1;    // 128 + signal when killed
  bool timed_out = false;
  std::string out, err;
  std::string error;
  bool ok() const { return started && !timed_out && exit_code == 0; }
  // What went wrong, for a message: the command's stderr (its own words), else why it failed.
  std::string message() const;
};

CommandResult run_command(const std::vector<std::string>& argv,
                          std::chrono::milliseconds timeout = std::chrono::seconds(30));

// One word quoted for a POSIX shell: 'it'\''s'.
std::string shell_quote(const std::string& word);

}  // namespace mesoshock::service
