#include "remote/command_support.hpp"

#include <iostream>
#include <stdexcept>

namespace mesoshock::cli::remote {

void add_connection_flags(CLI::App* sub, ConnectionFlags& flags) {
  sub->add_option("--server", flags.server,
                  "server HOST:PORT (env MESOSHOCK_SERVER, ~/.config/mesoshock/config "
                  "server=...; default 127.0.0.1:50051)");
  sub->add_option("--token-file", flags.token_file,
                  "file holding the server's token (env MESOSHOCK_TOKEN_FILE)");
  sub->add_option("--tls-ca", flags.tls_ca,
                  "PEM file of the CA that signed the server's certificate: connect with TLS "
                  "(env MESOSHOCK_TLS_CA)");
}

void run_guarded(CliContext& ctx, const std::function<int()>& body) {
  try {
    ctx.exit_code = body();
  } catch (const RemoteError& e) {
    std::cerr << "mesoshock: " << e.what() << "\n";
    ctx.exit_code = e.exit_code();
  } catch (const std::invalid_argument& e) {
    std::cerr << "mesoshock: " << e.what() << "\n";
    ctx.exit_code = kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "mesoshock: " << e.what() << "\n";
    ctx.exit_code = kExitJobFailed;
  }
}

std::unique_ptr<Connection> connect(const ConnectionFlags& flags) {
  auto conn = std::make_unique<Connection>(resolve_connection(flags));
  conn->ensure_connected();
  return conn;
}

v1::Job get_job(Connection& conn, const std::string& id) {
  v1::GetJobRequest req;
  req.set_id(id);
  v1::Job job;
  auto ctx = conn.context();
  conn.check(conn.stub().GetJob(ctx.get(), req, &job), "job " + id);
  return job;
}

}  // namespace mesoshock::cli::remote
