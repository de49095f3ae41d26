// mesoshock: the command-line client. Local theory and runs in-process; remote jobs over gRPC.
#include <exception>
#include <iostream>

#include "command_suggest.hpp"
#include "commands.hpp"
#include "mesoshock/build_version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"mesoshock: shock compaction of metal powders at the particle scale", "mesoshock"};
  app.require_subcommand(1);
  app.set_version_flag("--version", mesoshock::version_text("mesoshock"),
                       "print the version, the commit and the results revision, and exit");
  mesoshock::cli::CliContext ctx;
  mesoshock::cli::add_theory_commands(app, ctx);
  mesoshock::cli::add_run_command(app, ctx);
  mesoshock::cli::add_remote_commands(app, ctx);
  mesoshock::cli::add_campaign_command(app, ctx);
  mesoshock::cli::add_plot_command(app, ctx);
  mesoshock::cli::add_worker_command(app, ctx);
  mesoshock::cli::add_study_commands(app, ctx);
  mesoshock::cli::add_fields_command(app, ctx);
  mesoshock::cli::add_completion_command(app, ctx);
  if (auto unknown = mesoshock::cli::unknown_command_message(app, argc, argv)) {
    std::cerr << "mesoshock: " << *unknown << "\n";
    return 2;  // bad usage
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // bad usage is exit code 2
  } catch (const std::exception& e) {
    std::cerr << "mesoshock: error: " << e.what() << "\n";
    return ctx.exit_code != 0 ? ctx.exit_code : 2;
  }
  return ctx.exit_code;
}
