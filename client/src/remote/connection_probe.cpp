// Connection probe of the remote commands. See connection_probe.hpp.
#include "remote/connection_probe.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/ssl.h>
#include <openssl/x509v3.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>

namespace mesoshock::cli::remote {
namespace {

using Kind = ProbeResult::Kind;

struct Target {
  std::string host, port, unix_path;
};

Target parse_target(std::string s) {
  Target t;
  for (const char* scheme : {"dns:///", "dns:", "ipv4:", "ipv6:"}) {
    if (s.rfind(scheme, 0) == 0) {
      s = s.substr(std::strlen(scheme));
      break;
    }
  }
  if (s.rfind("unix:", 0) == 0) {
    t.unix_path = s.substr(5);
    return t;
  }
  if (!s.empty() && s.front() == '[') {
    const auto close = s.find(']');
    t.host = s.substr(1, close == std::string::npos ? std::string::npos : close - 1);
    if (close != std::string::npos && close + 1 < s.size() && s[close + 1] == ':') {
      t.port = s.substr(close + 2);
    }
  } else {
    const auto colon = s.rfind(':');
    t.host = colon == std::string::npos ? s : s.substr(0, colon);
    if (colon != std::string::npos) t.port = s.substr(colon + 1);
  }
  if (t.port.empty()) t.port = "443";  // gRPC's default port
  return t;
}

// A socket closed on scope exit.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) close(fd);
  }
};

bool connect_with_timeout(int fd, const sockaddr* a, socklen_t len, int timeout_ms,
                          std::string* error) {
  const int flags = fcntl(fd, F_GETFL, 0);
  fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  int rc = ::connect(fd, a, len);
  if (rc != 0 && errno == EINPROGRESS) {
    pollfd p{fd, POLLOUT, 0};
    rc = poll(&p, 1, timeout_ms);
    if (rc == 0) {
      *error = "timed out";
      return false;
    }
    int err = 0;
    socklen_t el = sizeof err;
    getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &el);
    if (err != 0) {
      *error = std::strerror(err);
      return false;
    }
    rc = 0;
  }
  if (rc != 0) {
    *error = std::strerror(errno);
    return false;
  }
  fcntl(fd, F_SETFL, flags);
  timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  return true;
}

// A connected TCP (or unix) socket, or -1 with the reason in *error.
int open_socket(const Target& t, int timeout_ms, std::string* error) {
  if (!t.unix_path.empty()) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, t.unix_path.c_str(), sizeof a.sun_path - 1);
    const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0) return -1;
    if (!connect_with_timeout(fd, reinterpret_cast<sockaddr*>(&a), sizeof a, timeout_ms, error)) {
      close(fd);
      return -1;
    }
    return fd;
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const int rc = getaddrinfo(t.host.c_str(), t.port.c_str(), &hints, &res);
  if (rc != 0) {
    *error = std::string("the name ") + t.host + " does not resolve (" + gai_strerror(rc) + ")";
    return -1;
  }
  int fd = -1;
  for (const addrinfo* a = res; a != nullptr && fd < 0; a = a->ai_next) {
    fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    if (!connect_with_timeout(fd, a->ai_addr, a->ai_addrlen, timeout_ms, error)) {
      close(fd);
      fd = -1;
    }
  }
  freeaddrinfo(res);
  return fd;
}

std::string ssl_error_text() {
  std::string out;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!out.empty()) out += "; ";
    out += buf;
  }
  return out;
}

bool is_ip_literal(const std::string& host) {
  unsigned char buf[sizeof(in6_addr)];
  return inet_pton(AF_INET, host.c_str(), buf) == 1 || inet_pton(AF_INET6, host.c_str(), buf) == 1;
}

// A TLS handshake on fd; verify: check the chain against ca_pem and the name against host.
// Returns true on success; otherwise *verify_error is the X509 verification result (or
// X509_V_OK when the handshake failed before any certificate was judged).
bool handshake(int fd, const std::string& host, bool verify, const std::string& ca_pem,
               long* verify_error, std::string* detail) {
  std::unique_ptr<SSL_CTX, decltype(&SSL_CTX_free)> ctx(SSL_CTX_new(TLS_client_method()),
                                                        SSL_CTX_free);
  if (!ctx) return false;
  // gRPC negotiates HTTP/2 by ALPN; a server that requires it answers the same way here.
  static const unsigned char alpn[] = {2, 'h', '2'};
  SSL_CTX_set_alpn_protos(ctx.get(), alpn, sizeof alpn);
  if (verify) {
    X509_STORE* store = SSL_CTX_get_cert_store(ctx.get());
    std::unique_ptr<BIO, decltype(&BIO_free)> bio(
        BIO_new_mem_buf(ca_pem.data(), static_cast<int>(ca_pem.size())), BIO_free);
    while (X509* cert = PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr)) {
      X509_STORE_add_cert(store, cert);
      X509_free(cert);
    }
    ERR_clear_error();
    SSL_CTX_set_verify(ctx.get(), SSL_VERIFY_PEER, nullptr);
  } else {
    SSL_CTX_set_verify(ctx.get(), SSL_VERIFY_NONE, nullptr);
  }
  std::unique_ptr<SSL, decltype(&SSL_free)> ssl(SSL_new(ctx.get()), SSL_free);
  SSL_set_fd(ssl.get(), fd);
  if (!host.empty() && !is_ip_literal(host)) SSL_set_tlsext_host_name(ssl.get(), host.c_str());
  if (verify && !host.empty()) {
    X509_VERIFY_PARAM* param = SSL_get0_param(ssl.get());
    if (is_ip_literal(host)) {
      X509_VERIFY_PARAM_set1_ip_asc(param, host.c_str());
    } else {
      X509_VERIFY_PARAM_set1_host(param, host.c_str(), 0);
    }
  }
  const int rc = SSL_connect(ssl.get());
  *verify_error = SSL_get_verify_result(ssl.get());
  if (rc == 1) {
    SSL_shutdown(ssl.get());
    return true;
  }
  *detail = ssl_error_text();
  if (detail->empty()) *detail = "the connection closed during the TLS handshake";
  return false;
}

}  // namespace

int count_pem_certificates(const std::string& pem) {
  std::unique_ptr<BIO, decltype(&BIO_free)> bio(
      BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())), BIO_free);
  int n = 0;
  while (X509* cert = PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr)) {
    ++n;
    X509_free(cert);
  }
  ERR_clear_error();
  return n;
}

ProbeResult probe_connection(const std::string& server, bool tls, const std::string& ca_pem,
                             double timeout_s) {
  const Target t = parse_target(server);
  const int timeout_ms = std::max(100, static_cast<int>(timeout_s * 1000));
  ProbeResult r;
  Fd sock;
  sock.fd = open_socket(t, timeout_ms, &r.detail);
  if (sock.fd < 0) {
    r.kind = Kind::kNoConnection;
    return r;
  }
  if (!t.unix_path.empty()) return r;  // no TLS over a local socket here
  long verify_error = X509_V_OK;
  if (!tls) {
    // Does the server answer a TLS handshake? Then it expects TLS and the client spoke plain.
    std::string detail;
    if (handshake(sock.fd, t.host, false, "", &verify_error, &detail)) {
      r.kind = Kind::kServerSpeaksTls;
    }
    return r;
  }
  std::string detail;
  if (handshake(sock.fd, t.host, true, ca_pem, &verify_error, &detail)) return r;
  if (verify_error == X509_V_ERR_HOSTNAME_MISMATCH ||
      verify_error == X509_V_ERR_IP_ADDRESS_MISMATCH) {
    r.kind = Kind::kNameMismatch;
    r.detail = X509_verify_cert_error_string(verify_error);
  } else if (verify_error != X509_V_OK) {
    r.kind = Kind::kUntrustedCert;
    r.detail = X509_verify_cert_error_string(verify_error);
  } else {
    r.kind = Kind::kServerNotTls;
    r.detail = detail;
  }
  return r;
}

}  // namespace mesoshock::cli::remote
