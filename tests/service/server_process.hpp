#pragma once
// A mesoshock-server child process on a loopback port chosen by the kernel (--listen
// 127.0.0.1:0): started with fork/exec, ready when it prints "listening on HOST:PORT", its
// stderr in a log file, stopped by a signal. Plus a client stub and the health check.
#include <fcntl.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <future>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mesoshock/v1/mesoshock.grpc.pb.h"

namespace mesoshock::test {

inline const std::string kServerBinary = MESOSHOCK_BINARY_DIR "/server/mesoshock-server";
inline const std::string kClientBinary = MESOSHOCK_BINARY_DIR "/client/mesoshock";

class ServerProcess {
 public:
  // args come after the binary; --listen 127.0.0.1:0 is added unless args hold --listen.
  // log: file that receives the server's stderr.
  ServerProcess(std::vector<std::string> args, const std::string& log, bool expect_ready = true) {
    bool has_listen = false;
    for (const auto& a : args) has_listen |= a == "--listen";
    if (!has_listen) {
      args.insert(args.begin(), "127.0.0.1:0");
      args.insert(args.begin(), "--listen");
    }
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork");
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (err >= 0) dup2(err, STDERR_FILENO);
      close(out[0]);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(kServerBinary.c_str()));
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(kServerBinary.c_str(), argv.data());
      _exit(127);
    }
    close(out[1]);
    out_fd_ = out[0];
    if (expect_ready) wait_ready();
  }
  ~ServerProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_fd_ >= 0) close(out_fd_);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& address() const { return address_; }
  int port() const { return port_; }
  pid_t pid() const { return pid_; }

  void signal(int sig) { ::kill(pid_, sig); }
  // Waits for the process to exit; returns its exit code (128 + signal if killed), -1 on timeout.
  int wait(std::chrono::seconds timeout = std::chrono::seconds(60)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        if (WIFEXITED(status)) return WEXITSTATUS(status);
        if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }

  std::unique_ptr<v1::Mesoshock::Stub> stub() const { return v1::Mesoshock::NewStub(channel()); }
  std::shared_ptr<grpc::Channel> channel() const {
    return grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
  }

 private:
  void wait_ready() {
    std::string buf;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_fd_, POLLIN, 0};
      if (poll(&p, 1, 100) > 0) {
        char c[256];
        const ssize_t n = read(out_fd_, c, sizeof c);
        if (n <= 0) break;
        buf.append(c, static_cast<size_t>(n));
        const auto at = buf.find("listening on ");
        const auto nl = at == std::string::npos ? std::string::npos : buf.find('\n', at);
        if (nl != std::string::npos) {
          address_ = buf.substr(at + 13, nl - at - 13);
          port_ = std::stoi(address_.substr(address_.rfind(':') + 1));
          return;
        }
      }
    }
    throw std::runtime_error("mesoshock-server did not print 'listening on' (got: " + buf + ")");
  }

  pid_t pid_ = -1;
  int out_fd_ = -1;
  bool exited_ = false;
  std::string address_;
  int port_ = 0;
};

// grpc.health.v1.Health/Check by hand (no health proto in the Debian packages): the request
// holds the service name as field 1 (empty: the server as a whole), the response field 1 is
// the status enum, SERVING = 1; -1 when the call fails (NOT_FOUND for an unknown name).
inline int health_status(const std::shared_ptr<grpc::Channel>& ch,
                         const std::string& service = "") {
  grpc::GenericStub stub(ch);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  std::string request;
  if (!service.empty()) {
    request = "\x0a";  // field 1, length-delimited
    request += static_cast<char>(service.size());
    request += service;
  }
  grpc::Slice slice(request);
  grpc::ByteBuffer req(&slice, 1), resp;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&ctx, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &req, &resp,
                 [&](grpc::Status s) { done.set_value(std::move(s)); });
  const grpc::Status st = done.get_future().get();
  if (!st.ok()) return -1;
  std::vector<grpc::Slice> slices;
  (void)resp.Dump(&slices);
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  if (bytes.size() >= 2 && bytes[0] == 0x08) return static_cast<unsigned char>(bytes[1]);
  return 0;  // status field absent: UNKNOWN (0)
}

inline std::unique_ptr<grpc::ClientContext> context(double seconds = 30,
                                                    const std::string& token = "") {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<long long>(seconds * 1000)));
  if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
  return ctx;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace mesoshock::test
