// Connection of the remote commands. See connection.hpp.
#include "remote/connection.hpp"

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace mesoshock::cli::remote {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

std::map<std::string, std::string> user_config() {
  std::string dir = env("XDG_CONFIG_HOME");
  if (dir.empty()) {
    const std::string home = env("HOME");
    if (home.empty()) return {};
    dir = home + "/.config";
  }
  std::ifstream in(dir + "/mesoshock/config");
  std::map<std::string, std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    const std::string l = trim(line);
    if (l.empty() || l[0] == '#') continue;
    const auto eq = l.find('=');
    if (eq == std::string::npos) continue;
    std::string key = trim(l.substr(0, eq));
    for (auto& c : key) {
      if (c == '_') c = '-';
    }
    out[key] = trim(l.substr(eq + 1));
  }
  return out;
}

std::string first_of(const std::string& a, const std::string& b, const std::string& c) {
  if (!a.empty()) return a;
  if (!b.empty()) return b;
  return c;
}

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw RemoteError(kExitBadInput,
                      "cannot read " + what + " " + path + " (" + std::strerror(errno) + ")");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::string Connection::unreachable_message(const ProbeResult& p) const {
  using Kind = ProbeResult::Kind;
  const std::string at = "the server at " + server_;
  switch (p.kind) {
    case Kind::kNoConnection:
      return "cannot reach a mesoshock server at " + server_ +
             (p.detail.empty() ? "" : " (" + p.detail + ")") +
             ": start one with mesoshock-server, or pass --server HOST:PORT "
             "(or set MESOSHOCK_SERVER)";
    case Kind::kServerSpeaksTls:
      return at +
             " speaks TLS and this client connected without it: pass --tls-ca FILE (the CA "
             "that signed the server's certificate; or set MESOSHOCK_TLS_CA)";
    case Kind::kServerNotTls:
      return "the TLS handshake with " + server_ + " failed (" + p.detail +
             "): the server does not seem to speak TLS; drop --tls-ca (and MESOSHOCK_TLS_CA, "
             "tls-ca in the config file) or start the server with --tls-cert and --tls-key";
    case Kind::kUntrustedCert:
      return at + " presented a certificate that the CA in --tls-ca does not vouch for (" +
             p.detail + "): pass the CA file that signed the server's certificate";
    case Kind::kNameMismatch:
      return at + " presented a certificate that does not name the host connected to (" + p.detail +
             "): connect by a name or address listed in the certificate's subjectAltName, "
             "or reissue the certificate with this one";
    case Kind::kOther:
      break;
  }
  return "cannot set up a gRPC connection to " + server_ +
         ": the server accepts connections and the TLS settings agree, but no gRPC channel "
         "came up within " +
         std::to_string(static_cast<int>(timeout_s_)) + " s (is it a mesoshock-server?)";
}

ResolvedConnection resolve_connection(const ConnectionFlags& flags) {
  const auto cfg = user_config();
  auto cfg_get = [&](const char* k) {
    auto it = cfg.find(k);
    return it == cfg.end() ? std::string() : it->second;
  };
  ResolvedConnection r;
  r.server = first_of(flags.server, env("MESOSHOCK_SERVER"),
                      first_of(cfg_get("server"), "127.0.0.1:50051", ""));
  const std::string token_file =
      first_of(flags.token_file, env("MESOSHOCK_TOKEN_FILE"), cfg_get("token-file"));
  if (!token_file.empty()) {
    r.token = trim(read_file(token_file, "token file"));
    if (r.token.empty()) throw RemoteError(kExitBadInput, "token file " + token_file + " is empty");
  }
  const std::string ca = first_of(flags.tls_ca, env("MESOSHOCK_TLS_CA"), cfg_get("tls-ca"));
  if (!ca.empty()) {
    r.tls = true;
    r.tls_ca_pem = read_file(ca, "TLS CA file");
    if (count_pem_certificates(r.tls_ca_pem) == 0) {
      throw RemoteError(
          kExitBadInput,
          "the TLS CA file " + ca + " holds no PEM certificate (-----BEGIN CERTIFICATE-----)");
    }
  }
  r.connect_timeout_s = flags.connect_timeout_s;
  return r;
}

int exit_code_for(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return kExitOk;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return kExitUnreachable;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return kExitResourceExhausted;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::NOT_FOUND:
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::OUT_OF_RANGE:
      return kExitBadInput;
    default:
      return kExitJobFailed;
  }
}

Connection::Connection(const ResolvedConnection& c)
    : server_(c.server),
      token_(c.token),
      timeout_s_(c.connect_timeout_s),
      tls_(c.tls),
      tls_ca_pem_(c.tls_ca_pem) {
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (c.tls) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = c.tls_ca_pem;
    creds = grpc::SslCredentials(ssl);
  } else {
    creds = grpc::InsecureChannelCredentials();
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  channel_ = grpc::CreateCustomChannel(server_, creds, args);
  stub_ = v1::Mesoshock::NewStub(channel_);
}

void Connection::ensure_connected() {
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<long long>(timeout_s_ * 1000));
  grpc_connectivity_state state = channel_->GetState(/*try_to_connect=*/true);
  while (state != GRPC_CHANNEL_READY) {
    if (state == GRPC_CHANNEL_TRANSIENT_FAILURE || state == GRPC_CHANNEL_SHUTDOWN) {
      // gRPC would retry with backoff until the deadline; a refused connection, a name that
      // does not resolve or a handshake that cannot succeed is not cured by waiting, so the
      // probe's answer ends it now. Only a failure the probe cannot explain is waited out.
      const ProbeResult why = probe_connection(server_, tls_, tls_ca_pem_, timeout_s_);
      if (why.kind != ProbeResult::Kind::kOther)
        throw RemoteError(kExitUnreachable, unreachable_message(why));
    }
    if (!channel_->WaitForStateChange(state, deadline)) {
      throw RemoteError(kExitUnreachable, unreachable_message(probe_connection(
                                              server_, tls_, tls_ca_pem_, timeout_s_)));
    }
    state = channel_->GetState(/*try_to_connect=*/true);
  }
}

std::unique_ptr<grpc::ClientContext> Connection::context(double deadline_s) const {
  auto ctx = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) ctx->AddMetadata("authorization", "Bearer " + token_);
  if (deadline_s > 0) {
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::milliseconds(static_cast<long long>(deadline_s * 1000)));
  }
  return ctx;
}

void Connection::check(const grpc::Status& st, const std::string& what) const {
  if (st.ok()) return;
  const int code = exit_code_for(st.error_code());
  if (code == kExitUnreachable) {
    throw RemoteError(code, what + ": the server at " + server_ + " is unavailable (" +
                                st.error_message() +
                                "); start mesoshock-server or pass --server HOST:PORT");
  }
  if (code == kExitResourceExhausted) {
    throw RemoteError(code, what + ": the server is out of a resource and refused (" +
                                st.error_message() + "); retry later or ask for less");
  }
  if (st.error_code() == grpc::StatusCode::INTERNAL && st.error_message().empty()) {
    // What gRPC answers for a request it could not parse, before any handler saw it.
    throw RemoteError(code, what +
                                ": the server could not read the request (INTERNAL, no "
                                "message): a string field that is not valid UTF-8?");
  }
  throw RemoteError(code, what + ": " + st.error_message());
}

}  // namespace mesoshock::cli::remote
