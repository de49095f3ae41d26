#pragma once
// Connection of the remote commands to a mesoshock-server: address, token and TLS from flags,
// environment or ~/.config/mesoshock/config, one channel and stub, calls that carry the token,
// and gRPC statuses turned into messages and the CLI's exit codes.
#include <grpcpp/grpcpp.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "mesoshock/v1/mesoshock.grpc.pb.h"
#include "remote/connection_probe.hpp"

namespace mesoshock::cli::remote {

// Exit codes of the CLI (commands.hpp).
inline constexpr int kExitOk = 0;
inline constexpr int kExitJobFailed = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitUnreachable = 3;
// The server refused for want of a resource (RESOURCE_EXHAUSTED): its disk, its queue, the
// rate limit, a job larger than it takes. Retry later or ask for less; not a bad input.
inline constexpr int kExitResourceExhausted = 4;

// A failure with the exit code it maps to; the message is printed as "mesoshock: MESSAGE".
class RemoteError : public std::runtime_error {
 public:
  RemoteError(int exit_code, const std::string& message)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

struct ConnectionFlags {
  std::string server;      // --server
  std::string token_file;  // --token-file
  std::string tls_ca;      // --tls-ca: PEM roots; set means TLS
  double connect_timeout_s = 5;
};

// Where each setting comes from: flag > environment (MESOSHOCK_SERVER, MESOSHOCK_TOKEN_FILE,
// MESOSHOCK_TLS_CA) > config file ($XDG_CONFIG_HOME or ~/.config, mesoshock/config:
// server=..., token-file=..., tls-ca=...) > default 127.0.0.1:50051.
struct ResolvedConnection {
  std::string server;
  std::string token;  // read from the token file; empty: none
  std::string tls_ca_pem;
  bool tls = false;
  double connect_timeout_s = 5;
};
ResolvedConnection resolve_connection(const ConnectionFlags& flags);

class Connection {
 public:
  explicit Connection(const ResolvedConnection& c);
  // Waits for the channel; throws RemoteError(kExitUnreachable) naming what failed (nothing
  // listening, TLS on one side only, an untrusted or misnamed certificate) and what to do.
  void ensure_connected();
  // A context carrying the token; deadline_s <= 0: none (streams).
  std::unique_ptr<grpc::ClientContext> context(double deadline_s = 30) const;
  v1::Mesoshock::Stub& stub() { return *stub_; }
  const std::string& server() const { return server_; }
  // Throws RemoteError for a failed status: the server's message and the mapped exit code.
  void check(const grpc::Status& st, const std::string& what) const;

 private:
  std::string unreachable_message(const ProbeResult& probe) const;

  std::string server_;
  std::string token_;
  double timeout_s_;
  bool tls_;
  std::string tls_ca_pem_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Mesoshock::Stub> stub_;
};

// INVALID_ARGUMENT, NOT_FOUND, UNAUTHENTICATED, ... -> 2; UNAVAILABLE and DEADLINE_EXCEEDED ->
// 3; RESOURCE_EXHAUSTED -> 4; anything else -> 1.
int exit_code_for(grpc::StatusCode code);

}  // namespace mesoshock::cli::remote
