// mesoshock-server: store + scheduler + gRPC service, signal-driven shutdown.
#include "server.hpp"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "log.hpp"
#include "queue.hpp"
#include "request_status.hpp"
#include "service.hpp"
#include "slurm_executor.hpp"
#include "store.hpp"

namespace mesoshock::service {
namespace {

std::string read_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(std::string("cannot read ") + what + " " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string read_token(const std::string& path) {
  std::string t = read_file(path, "token file");
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
  if (t.empty()) throw ConfigError("token file " + path + " is empty");
  if (t.find_first_of(" \t\r\n") != std::string::npos) {
    throw ConfigError("token file " + path + " must hold one token without white space");
  }
  return t;
}

// Why a database or data directory cannot be used, when the cause is permissions: SQLite
// says only "unable to open database file".
std::string unwritable_hint(const ServerConfig& cfg) {
  std::string hint;
  auto check = [&](const std::filesystem::path& p, const char* what) {
    if (!p.empty() && access(p.c_str(), W_OK) != 0) {
      hint += std::string("; ") + what + " " + p.string() + " is not writable (" +
              std::strerror(errno) + ")";
    }
  };
  std::filesystem::path dbp(cfg.db);
  const auto parent = dbp.parent_path().empty() ? std::filesystem::path(".") : dbp.parent_path();
  std::error_code ec;
  if (std::filesystem::exists(dbp, ec)) check(dbp, "the database file");
  check(parent, "its directory");
  if (std::filesystem::path(cfg.data_dir) != parent) check(cfg.data_dir, "the data directory");
  return hint;
}

// The host part of the listen address with the port the server actually got.
std::string bound_address(const std::string& listen, int port) {
  if (listen.rfind("unix:", 0) == 0) return listen;
  const auto colon = listen.rfind(':');
  const std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  return host + ":" + std::to_string(port);
}

void log_stats(Scheduler& s) {
  const SchedulerStats st = s.stats();
  auto n = [&](JobState k) {
    auto it = st.jobs.find(k);
    return std::to_string(it == st.jobs.end() ? 0 : it->second);
  };
  std::ostringstream rate;
  rate.precision(4);
  rate << st.cell_updates_per_s;
  log_info("stats", {{"queued", n(JobState::kQueued)},
                     {"running", n(JobState::kRunning)},
                     {"succeeded", n(JobState::kSucceeded)},
                     {"failed", n(JobState::kFailed)},
                     {"cancelled", n(JobState::kCancelled)},
                     {"cell_updates_per_s", rate.str()}});
}

// The mesoshock binary the Slurm batch jobs run: slurm-worker, else the one installed beside
// this binary (bin/ beside sbin/, or the build tree's client/ beside server/).
std::string find_worker_binary(const ServerConfig& cfg) {
  namespace fs = std::filesystem;
  if (!cfg.slurm_worker.empty()) return fs::absolute(cfg.slurm_worker).string();
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path dir = self.parent_path();
    for (const fs::path& p : {dir / "mesoshock", dir.parent_path() / "bin" / "mesoshock",
                              dir.parent_path() / "client" / "mesoshock"}) {
      if (fs::exists(p, ec)) return p.string();
    }
  }
  throw ConfigError(
      "--executor slurm: cannot find the mesoshock binary beside mesoshock-server; name it "
      "with --slurm-worker PATH (a path the compute nodes see)");
}

SlurmOptions slurm_options(const ServerConfig& cfg) {
  SlurmOptions o;
  o.partition = cfg.slurm_partition;
  o.account = cfg.slurm_account;
  o.extra_options = cfg.slurm_options;
  o.worker_binary = find_worker_binary(cfg);
  o.time_margin = cfg.slurm_time_margin;
  o.time_limit_min = static_cast<int>(cfg.slurm_time_limit_min);
  o.mem_mb = cfg.slurm_mem_mb;
  o.max_retries = static_cast<int>(cfg.slurm_max_retries);
  o.max_submitted = static_cast<int>(cfg.slurm_max_submitted);
  auto ms = [](double s) { return std::chrono::milliseconds(static_cast<long long>(s * 1000)); };
  o.poll_min = ms(cfg.slurm_poll_min_s);
  o.poll_max = ms(cfg.slurm_poll_max_s);
  return o;
}

}  // namespace

int run_server(const ServerConfig& cfg) {
  // Signals are taken by sigtimedwait below: block them before any thread starts, so that no
  // gRPC or worker thread receives them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::string token;
  std::shared_ptr<grpc::ServerCredentials> creds;
  try {
    if (!cfg.token_file.empty()) token = read_token(cfg.token_file);
    const bool tls = !cfg.tls_cert.empty();
    const ListenAddressCheck where = check_listen_address(cfg.listen);
    if (!where.loopback && !(tls && !token.empty()) && !cfg.insecure_allow_remote) {
      throw ConfigError("refusing to listen on non-loopback address " + cfg.listen + " (" +
                        where.detail +
                        ") without both TLS (--tls-cert, --tls-key) and a token (--token-file); "
                        "pass --insecure-allow-remote to do it anyway");
    }
    if (tls) {
      grpc::SslServerCredentialsOptions ssl;
      ssl.pem_key_cert_pairs.push_back(
          {read_file(cfg.tls_key, "TLS key"), read_file(cfg.tls_cert, "TLS certificate")});
      creds = grpc::SslServerCredentials(ssl);
    } else {
      creds = grpc::InsecureServerCredentials();
    }
    std::filesystem::create_directories(cfg.data_dir);
    if (access(cfg.data_dir.c_str(), W_OK) != 0) {
      throw ConfigError("the data directory " + cfg.data_dir + " is not writable (" +
                        std::strerror(errno) + "): jobs write their fields there");
    }
    const auto db_parent = std::filesystem::path(cfg.db).parent_path();
    if (!db_parent.empty()) std::filesystem::create_directories(db_parent);
  } catch (const std::exception& e) {
    std::cerr << "mesoshock-server: " << e.what() << "\n";
    return 2;
  }

  std::unique_ptr<Store> store;
  try {
    store = std::make_unique<Store>(cfg.db);
  } catch (const std::exception& e) {
    std::cerr << "mesoshock-server: cannot open the database " << cfg.db << ": " << e.what()
              << unwritable_hint(cfg) << "\n";
    return 2;
  }

  SchedulerOptions sopt;
  sopt.workers = cfg.workers;
  // Absolute, so that the HDF5 paths stored with the results name their files from anywhere.
  sopt.data_dir = std::filesystem::absolute(cfg.data_dir).lexically_normal().string();
  sopt.limits.max_cells = cfg.max_cells;
  sopt.max_queued = static_cast<std::size_t>(cfg.max_queued);
  sopt.progress_interval_s = cfg.progress_interval_s;
  sopt.paused = cfg.paused;
  sopt.max_cell_updates = cfg.max_cell_updates;
  if (cfg.executor == "slurm") {
    try {
      const SlurmOptions so = slurm_options(cfg);
      slurm_startup_checks(so, cfg.data_dir);
      sopt.executor = std::make_shared<SlurmExecutor>(so);
    } catch (const std::exception& e) {
      std::cerr << "mesoshock-server: " << e.what() << "\n";
      return 2;
    }
  }
  // Health follows the disks: NOT_SERVING while the server is out of space (set once the gRPC
  // server exists; the scheduler reports only after start()), never again once shutting down.
  std::atomic<grpc::Server*> health_target{nullptr};
  std::atomic<bool> stopping{false};
  sopt.on_space_change = [&](bool has_space) {
    grpc::Server* s = health_target.load();
    if (s && !stopping.load()) s->GetHealthCheckService()->SetServingStatus(has_space);
  };
  Scheduler scheduler(*store, sopt);
  bool serving = true;  // as last set by the loop below, which reconciles it with the scheduler

  ServiceOptions vopt;
  vopt.token = token;
  vopt.submit_rate_per_s = cfg.rate_limit;
  vopt.submit_burst = cfg.rate_burst;
  vopt.max_message_bytes = cfg.max_message_bytes;
  MesoshockService service(*store, scheduler, vopt);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(cfg.listen, creds, &port);
  builder.RegisterService(&service);
  builder.SetMaxReceiveMessageSize(static_cast<int>(cfg.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(cfg.max_message_bytes));
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(make_request_status_interceptor_factory());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || (port == 0 && cfg.listen.rfind("unix:", 0) != 0)) {
    std::cerr << "mesoshock-server: cannot listen on " << cfg.listen
              << " (address in use or not valid)\n";
    return 2;
  }
  // The default health service knows only the whole server ("") until a service is named to
  // it: name the API, so that a check for mesoshock.v1.Mesoshock answers (SetServingStatus(bool)
  // below then moves both together).
  server->GetHealthCheckService()->SetServingStatus(v1::Mesoshock::service_full_name(), true);
  health_target = server.get();
  try {
    scheduler.start();
  } catch (const std::exception& e) {
    std::cerr << "mesoshock-server: " << e.what() << "\n";
    server->Shutdown();
    return 1;
  }
  // Studies after the scheduler: a resumed study finds the queue loaded.
  StudyManager studies(*store, scheduler);
  studies.start();
  service.set_studies(&studies);

  const std::string addr = bound_address(cfg.listen, port);
  log_info("server_started", {{"listen", addr},
                              {"db", cfg.db},
                              {"data_dir", cfg.data_dir},
                              {"executor", cfg.executor},
                              {"workers", std::to_string(scheduler.workers())},
                              {"tls", cfg.tls_cert.empty() ? "off" : "on"},
                              {"auth", token.empty() ? "off" : "token"}});
  std::printf("listening on %s\n", addr.c_str());
  std::fflush(stdout);

  // Serve until a signal; log statistics meanwhile.
  using Clock = std::chrono::steady_clock;
  auto next_stats = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(cfg.stats_interval_s));
  int sig = 0;
  for (;;) {
    timespec ts{0, 200 * 1000 * 1000};
    sig = sigtimedwait(&signals, nullptr, &ts);
    if (sig == SIGTERM || sig == SIGINT) break;
    // Two reports from two threads may arrive out of order; the state itself decides.
    const bool has_space = !scheduler.out_of_space();
    if (has_space != serving) {
      serving = has_space;
      server->GetHealthCheckService()->SetServingStatus(has_space);
    }
    if (cfg.stats_interval_s > 0 && Clock::now() >= next_stats) {
      log_stats(scheduler);
      next_stats = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(cfg.stats_interval_s));
    }
  }

  ShutdownMode mode = cfg.on_shutdown == "finish" ? ShutdownMode::kFinish : ShutdownMode::kRequeue;
  log_info("shutdown",
           {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}, {"on_shutdown", cfg.on_shutdown}});
  stopping = true;
  server->GetHealthCheckService()->SetServingStatus(false);
  service.begin_shutdown();
  // The studies stop first (left running in the store, resumed at the next start), so that
  // none sees its runs requeued or refused as a failure.
  studies.shutdown();
  // The scheduler stops in its own thread so that a second signal can turn "finish" into
  // "requeue" while running jobs are being waited for.
  std::atomic<bool> done{false};
  std::thread stopper([&] {
    scheduler.shutdown(mode);
    done = true;
  });
  while (!done) {
    timespec ts{0, 100 * 1000 * 1000};
    const int again = sigtimedwait(&signals, nullptr, &ts);
    if ((again == SIGTERM || again == SIGINT) && mode == ShutdownMode::kFinish) {
      log_info("shutdown", {{"signal", "again"}, {"on_shutdown", "requeue"}});
      mode = ShutdownMode::kRequeue;
      scheduler.shutdown(ShutdownMode::kRequeue);  // cancels the running jobs, they requeue
    }
  }
  stopper.join();
  // In-flight unary calls take milliseconds and the watch streams have ended; an idle client
  // connection would otherwise hold the sync server's Shutdown to its full deadline.
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  log_stats(scheduler);
  log_info("server_stopped", {});
  return 0;
}

}  // namespace mesoshock::service
