// mesoshock worker RUN_DIR: runs one job of a mesoshock-server from its run directory in the
// server's data directory (what the server's Slurm batch jobs execute). See server/src/worker.hpp.
#include <iostream>
#include <string>

#include "commands.hpp"
#include "worker.hpp"

namespace mesoshock::cli {

void add_worker_command(CLI::App& app, CliContext& ctx) {
  auto run_dir = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "worker",
      "Run one job of a mesoshock-server from DATA_DIR/jobs/<id>.run (the command its Slurm "
      "batch jobs run)");
  sub->add_option("run-dir", *run_dir, "the job's run directory, DATA_DIR/jobs/<id>.run")
      ->required();
  sub->callback([run_dir, &ctx] { ctx.exit_code = service::run_worker(*run_dir, std::cerr); });
}

}  // namespace mesoshock::cli
