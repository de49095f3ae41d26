#pragma once
// What every command that talks to a server shares: the connection flags, the mapping of a
// command's failures to a message and an exit code, and the calls several commands make.
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

#include "commands.hpp"
#include "remote/connection.hpp"

namespace mesoshock::cli::remote {

// --server, --token-file, --tls-ca on a subcommand.
void add_connection_flags(CLI::App* sub, ConnectionFlags& flags);

// Runs a command body and sets ctx.exit_code: the body's return value, or for a failure the
// code it maps to (RemoteError: its own; std::invalid_argument: bad input; anything else: job
// failed), with "mesoshock: MESSAGE" on stderr.
void run_guarded(CliContext& ctx, const std::function<int()>& body);

// A connection from the flags, checked to answer (throws RemoteError: unreachable).
std::unique_ptr<Connection> connect(const ConnectionFlags& flags);

// GetJob; throws RemoteError naming the job when the server refuses.
v1::Job get_job(Connection& conn, const std::string& id);

}  // namespace mesoshock::cli::remote
