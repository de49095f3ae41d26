#pragma once
// mesoshock-server as a function: opens the store, starts the workers and the gRPC server,
// prints "listening on HOST:PORT" on stdout when ready, and serves until SIGTERM or SIGINT.
#include "config.hpp"

namespace mesoshock::service {

// Returns the process exit code: 0 after a clean shutdown, 2 for a configuration that cannot
// start (the reason on stderr), 1 for a failure while serving.
int run_server(const ServerConfig& config);

}  // namespace mesoshock::service
