#pragma once
// The mesoshock CLI is a set of subcommand groups, each in its own file, registered on one
// CLI11 app by main.cpp. A command sets ctx.exit_code: 0 success, 1 job failed, 2 bad usage or
// input, 3 server unreachable, 4 the server out of a resource (remote commands).
#include <CLI/CLI.hpp>

namespace mesoshock::cli {

struct CliContext {
  int exit_code = 0;
};

void add_theory_commands(CLI::App& app, CliContext& ctx);  // materials, predict, hugoniot
void add_run_command(CLI::App& app, CliContext& ctx);      // run (local, in-process)
void add_remote_commands(CLI::App& app, CliContext& ctx);  // submit, watch, list, ... (gRPC)
void add_campaign_command(CLI::App& app, CliContext& ctx);
void add_plot_command(CLI::App& app, CliContext& ctx);
void add_fields_command(CLI::App& app, CliContext& ctx);  // fields ID --out F.h5 (GetFieldsFile)
void add_worker_command(CLI::App& app, CliContext& ctx);  // worker (a server's batch job)
void add_study_commands(CLI::App& app, CliContext& ctx);  // ensemble, transition, map
// completion bash|zsh, generated from the commands registered on app before it runs.
void add_completion_command(CLI::App& app, CliContext& ctx);

}  // namespace mesoshock::cli
