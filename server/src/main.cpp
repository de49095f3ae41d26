// mesoshock-server: the job server of mesoshock (gRPC, SQLite queue, worker pool).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>

#include "config.hpp"
#include "mesoshock/build_version.hpp"
#include "server.hpp"

namespace {

constexpr const char* kDescription = R"(NAME
    mesoshock-server - run shock-compaction jobs for remote mesoshock clients

SYNOPSIS
    mesoshock-server [--listen HOST:PORT] [--data-dir DIR] [--db FILE] [--workers N]
                     [--config FILE] [--token-file FILE] [--tls-cert FILE --tls-key FILE]
                     [--on-shutdown requeue|finish]
                     [--executor slurm --slurm-partition P [--slurm-account A]
                      [--slurm-option OPT]...] [options]

DESCRIPTION
    Serves the mesoshock.v1.Mesoshock gRPC API (with health checking and reflection, so
    grpcurl works). Submitted jobs are validated, stored in a SQLite database and run by a
    pool of workers in priority order, then submission order. Each job's profiles and final
    fields are written to DATA_DIR/jobs/<id>.h5. With --executor slurm each job is a Slurm
    batch job running `mesoshock worker` on a node that shares DATA_DIR (docs/cluster.md).
    Prints "listening on HOST:PORT" on stdout when ready; with port 0 the port chosen is
    printed. One log line per job event on stderr.)";

constexpr const char* kFooter = R"(
CONFIGURATION
    Each option KEY (the long name without dashes) may also come from the environment as
    MESOSHOCK_<KEY> (MESOSHOCK_LISTEN, MESOSHOCK_DB, MESOSHOCK_DATA_DIR, MESOSHOCK_WORKERS, ...)
    or from the config file (--config FILE or MESOSHOCK_CONFIG) as key=value lines or one JSON
    object. Precedence: flag > environment > config file > default.

SECURITY
    A non-loopback --listen address needs TLS and a token, or --insecure-allow-remote. The
    token is read from --token-file, never from the command line; clients send it as
    "authorization: Bearer <token>".

SIGNALS
    SIGTERM, SIGINT: stop accepting jobs (UNAVAILABLE), then requeue the running jobs (they
    run again after the next start) or let them finish (--on-shutdown=finish; a second signal
    requeues them), and exit 0. A server that is killed leaves its running jobs to be run
    again at the next start; no job or result is lost or counted twice.

EXIT STATUS
    0 clean shutdown, 1 failure while serving, 2 bad configuration.

SEE ALSO
    mesoshock(1), docs/service.md)";

}  // namespace

int main(int argc, char** argv) {
  using namespace mesoshock::service;
  CLI::App app{kDescription, "mesoshock-server"};
  app.footer(kFooter);
  app.get_formatter()->column_width(34);
  app.set_version_flag("--version", mesoshock::version_text("mesoshock-server"),
                       "print the version, the commit and the results revision, and exit");

  std::map<std::string, std::string> values;
  std::map<std::string, CLI::Option*> options;
  std::map<std::string, bool> switches;
  for (const auto& k : config_keys()) {
    const std::string name = std::string("--") + k.key;
    if (k.is_flag) {
      switches[k.key] = false;
      options[k.key] = app.add_flag(name, switches[k.key], k.help);
    } else {
      options[k.key] = app.add_option(name, values[k.key], k.help);
      // Given more than once, the values are kept in order, separated by a space.
      if (std::string(k.key) == "slurm-option") {
        options[k.key]->multi_option_policy(CLI::MultiOptionPolicy::Join)->delimiter(' ');
      }
    }
  }
  std::string config_file;
  app.add_option("--config", config_file,
                 "config file: key=value lines or a JSON object with the keys above");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    // Only what was given on the command line forms the flag layer.
    std::map<std::string, std::string> flags;
    for (const auto& [key, opt] : options) {
      if (opt->count() == 0) continue;
      flags[key] = switches.count(key) ? (switches[key] ? "true" : "false") : values[key];
    }
    auto env = env_layer([](const char* n) { return std::getenv(n); });
    if (config_file.empty()) {
      if (const char* c = std::getenv("MESOSHOCK_CONFIG"); c && *c) config_file = c;
    }
    std::map<std::string, std::string> file;
    if (!config_file.empty()) file = read_config_file(config_file);
    const ServerConfig cfg = resolve_config(flags, env, file);
    return run_server(cfg);
  } catch (const ConfigError& e) {
    std::cerr << "mesoshock-server: " << e.what() << "\n";
    return 2;
  }
}
