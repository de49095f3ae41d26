#pragma once
// Why a channel to a server did not come up, found by trying the steps gRPC took: a TCP
// connection, then a TLS handshake with the same roots and host name check. gRPC itself only
// says that the channel is not ready.
#include <string>

namespace mesoshock::cli::remote {

struct ProbeResult {
  enum class Kind {
    kNoConnection,     // nothing accepts TCP connections there (or the name does not resolve)
    kServerSpeaksTls,  // a plaintext client met a TLS server
    kServerNotTls,     // a TLS client met a server that does not speak TLS
    kUntrustedCert,    // the certificate does not chain to the given roots
    kNameMismatch,     // the certificate does not name the host connected to
    kOther,            // the connection and any handshake work: something else failed
  };
  Kind kind = Kind::kOther;
  std::string detail;  // the system's or the TLS library's words
};

// server: HOST:PORT, [V6]:PORT, optionally behind dns:///, ipv4: or ipv6:. unix: sockets are
// tried as a connection only. timeout_s bounds each step.
ProbeResult probe_connection(const std::string& server, bool tls, const std::string& ca_pem,
                             double timeout_s);

// Certificates in a PEM text; 0 when it holds none (a wrong or damaged --tls-ca file).
int count_pem_certificates(const std::string& pem);

}  // namespace mesoshock::cli::remote
