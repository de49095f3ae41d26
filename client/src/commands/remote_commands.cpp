// Remote commands: jobs on a mesoshock-server over gRPC.
//   mesoshock submit [scene flags] [--spec FILE.json] [--label K=V]... [--priority N] [--fresh]
//                    [--watch]
//   mesoshock watch ID          mesoshock list [--state S] [--label K=V] [--material M]
//   mesoshock show ID           mesoshock cancel ID          mesoshock result ID
//   mesoshock profiles ID [-o|--output csv|json] [--out FILE]
// Every command takes --server, --token-file, --tls-ca and -o|--output table|json (profiles:
// csv|json); -o is always the output format, never a file.
// Exit codes: 0 success, 1 job failed, 2 bad usage or input, 3 server unreachable (or the
// connection could not be set up: TLS), 4 the server is out of a resource (disk, queue, rate).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "job_kind.hpp"
#include "local_jobs.hpp"
#include "output_flag.hpp"
#include "proto_json.hpp"
#include "remote/command_support.hpp"
#include "remote/connection.hpp"
#include "remote/format.hpp"
#include "remote/scene_flags.hpp"

namespace mesoshock::cli {
namespace {

using namespace remote;

struct Common {
  ConnectionFlags conn;
  std::string output = "table";
  bool json() const { return output == "json"; }
};

void add_common(CLI::App* sub, Common& c) {
  add_connection_flags(sub, c.conn);
  add_output_flag(sub, c.output);
}

std::unique_ptr<Connection> connect(const Common& c) {
  return remote::connect(c.conn);
}

std::map<std::string, std::string> parse_labels(const std::vector<std::string>& items) {
  std::map<std::string, std::string> out;
  for (const auto& kv : items) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--label must be KEY=VALUE (got '" + kv + "')");
    }
    out[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// watch

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) {
  g_interrupted = true;
}

// Streams a job's events until it ends. Ctrl-C stops the watching, not the job.
int watch_job(Connection& conn, const std::string& id, bool json) {
  g_interrupted = false;
  struct sigaction sa {
  }, old{};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old);

  v1::WatchJobRequest req;
  req.set_id(id);
  auto ctx = conn.context(0);
  auto reader = conn.stub().WatchJob(ctx.get(), req);
  std::atomic<bool> done{false};
  std::thread canceller([&] {
    while (!done) {
      if (g_interrupted) {
        ctx->TryCancel();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });

  // stdout holds what the command answers (the result table, or with -o json the events);
  // what happens on the way (state changes, frames, the bar) goes to stderr, the bar only on a
  // terminal.
  const bool tty = !json && isatty(STDERR_FILENO);
  bool bar_shown = false;
  auto clear_bar = [&] {
    if (bar_shown) {
      std::cerr << "\r\033[K" << std::flush;
      bar_shown = false;
    }
  };
  v1::Job last;
  bool have_job = false;
  v1::WatchEvent ev;
  while (reader->Read(&ev)) {
    if (json) {
      std::cout << to_json(ev, false) << "\n" << std::flush;
    }
    switch (ev.event_case()) {
      case v1::WatchEvent::kProgress:
        if (json) break;
        if (tty) {
          std::cerr << "\r\033[K" << progress_bar(ev.progress()) << std::flush;
          bar_shown = true;
        }
        break;
      case v1::WatchEvent::kFrame:
        if (json) break;
        clear_bar();
        std::cerr << frame_summary(ev.frame()) << "\n" << std::flush;
        break;
      case v1::WatchEvent::kJob:
        if (!json && (!have_job || ev.job().state() != last.state())) {
          if (bar_shown && ev.job().state() == v1::JOB_STATE_SUCCEEDED) {
            // The bar's last word: the run has reached its end.
            v1::Progress done = ev.job().progress();
            done.set_fraction(1.0);
            done.set_eta_s(0);
            std::cerr << "\r\033[K" << progress_bar(done) << "\n";
            bar_shown = false;
          }
          clear_bar();
          std::cerr << "job " << ev.job().id() << " " << state_text(ev.job().state()) << "\n"
                    << std::flush;
        }
        last = ev.job();
        have_job = true;
        break;
      default:
        break;
    }
  }
  done = true;
  canceller.join();
  const grpc::Status st = reader->Finish();
  sigaction(SIGINT, &old, nullptr);
  clear_bar();
  if (g_interrupted) {
    std::cerr << "mesoshock: stopped watching " << id << "; the job goes on (mesoshock watch " << id
              << " to resume, mesoshock cancel " << id << " to stop it)\n";
    return kExitOk;
  }
  conn.check(st, "watch " + id);
  if (!have_job) throw RemoteError(kExitJobFailed, "watch " + id + ": the stream ended early");
  if (!json) {
    if (last.state() == v1::JOB_STATE_SUCCEEDED) {
      print_result_table(std::cout, last.result());
    } else if (!last.error().empty()) {
      std::cerr << "error: " << last.error() << "\n";
    }
  }
  return last.state() == v1::JOB_STATE_SUCCEEDED ? kExitOk : kExitJobFailed;
}

// ---------------------------------------------------------------------------------------------

void add_submit(CLI::App& app, CliContext& ctx) {
  struct State {
    Common common;
    SceneFlags scene;
    std::vector<std::string> labels;
    std::optional<int> priority;
    bool fresh = false, watch = false;
  };
  auto st = std::make_shared<State>();
  auto* sub = app.add_subcommand("submit", "submit a job to the server; prints its id");
  add_scene_flags(sub, st->scene);
  sub->add_option("--label", st->labels, "label KEY=VALUE (repeatable), e.g. campaign=table10");
  sub->add_option("--priority", st->priority, "higher runs first (default 0)");
  sub->add_flag("--fresh", st->fresh, "run again even if an identical spec has a stored result");
  sub->add_flag("--watch", st->watch, "watch the job to its end (exit 1 if it fails)");
  add_common(sub, st->common);
  sub->callback([st, &ctx] {
    run_guarded(ctx, [&]() -> int {
      v1::SubmitJobRequest req;
      *req.mutable_spec() = build_job_spec(st->scene);
      auto& spec = *req.mutable_spec();
      for (const auto& [k, v] : parse_labels(st->labels)) (*spec.mutable_labels())[k] = v;
      if (st->priority) spec.set_priority(*st->priority);
      if (st->fresh) spec.set_fresh(true);
      service::check_utf8_strings(spec, "spec");  // else the server cannot even parse it
      spec = service::flat_spec(spec);            // the form every server reads
      auto conn = connect(st->common);
      v1::Job job;
      auto c = conn->context();
      conn->check(conn->stub().SubmitJob(c.get(), req, &job), "submit");
      if (st->common.json()) {
        std::cout << to_json(job, !st->watch) << "\n" << std::flush;
      } else {
        std::cout << job.id() << "\n" << std::flush;
        if (job.result().from_cache()) {
          std::cerr << "mesoshock: answered from the stored result of " << job.cached_from()
                    << " (--fresh runs it again)\n";
        }
      }
      if (!st->watch) return kExitOk;
      return watch_job(*conn, job.id(), st->common.json());
    });
  });
}

void add_watch(CLI::App& app, CliContext& ctx) {
  struct State {
    Common common;
    std::string id;
  };
  auto st = std::make_shared<State>();
  auto* sub = app.add_subcommand(
      "watch", "follow a job: progress, profile frames, the final result (Ctrl-C stops watching)");
  sub->add_option("id", st->id, "job id")->required();
  add_common(sub, st->common);
  sub->callback([st, &ctx] {
    run_guarded(ctx, [&]() -> int {
      auto conn = connect(st->common);
      return watch_job(*conn, st->id, st->common.json());
    });
  });
}

v1::JobState parse_state(const std::string& s) {
  if (s == "queued") return v1::JOB_STATE_QUEUED;
  if (s == "running") return v1::JOB_STATE_RUNNING;
  if (s == "succeeded") return v1::JOB_STATE_SUCCEEDED;
  if (s == "failed") return v1::JOB_STATE_FAILED;
  if (s == "cancelled") return v1::JOB_STATE_CANCELLED;
  throw std::invalid_argument("--state must be queued, running, succeeded, failed or cancelled");
}

void add_list(CLI::App& app, CliContext& ctx) {
  struct State {
    Common common;
    std::string state, material;
    std::vector<std::string> labels;
    int limit = 50;
    std::string db;
  };
  auto st = std::make_shared<State>();
  auto* sub = app.add_subcommand("list", "list jobs, newest first");
  sub->add_option("--db", st->db,
                  "list the local runs of this database (mesoshock run's; see "
                  "MESOSHOCK_LOCAL_DB) instead of a server's jobs");
  sub->add_option("--state", st->state, "only jobs in this state")
      ->check(CLI::IsMember({"queued", "running", "succeeded", "failed", "cancelled"}));
  sub->add_option("--label", st->labels, "only jobs with this label KEY=VALUE (repeatable)");
  sub->add_option("--material", st->material, "only jobs of this material");
  sub->add_option("--limit", st->limit, "at most this many jobs (default 50)")
      ->check(CLI::Range(1, 1000000));
  add_common(sub, st->common);
  sub->callback([st, &ctx] {
    run_guarded(ctx, [&]() -> int {
      v1::ListJobsRequest req;
      if (!st->state.empty()) req.set_state(parse_state(st->state));
      for (const auto& [k, v] : parse_labels(st->labels)) (*req.mutable_labels())[k] = v;
      req.set_material(st->material);
      service::check_utf8_strings(req, "list");
      std::vector<v1::Job> jobs;
      if (!st->db.empty()) {
        service::JobFilter f;
        if (!st->state.empty()) f.state = service::state_from_name(st->state);
        f.labels = parse_labels(st->labels);
        f.material = st->material;
        f.limit = st->limit;
        jobs = local_jobs(f, st->db);
      }
      auto conn = st->db.empty() ? connect(st->common) : nullptr;
      while (conn && static_cast<int>(jobs.size()) < st->limit) {
        req.set_page_size(std::min(1000, st->limit - static_cast<int>(jobs.size())));
        v1::ListJobsResponse resp;
        auto c = conn->context();
        conn->check(conn->stub().ListJobs(c.get(), req, &resp), "list");
        for (const auto& j : resp.jobs()) jobs.push_back(j);
        if (resp.next_page_token().empty()) break;
        req.set_page_token(resp.next_page_token());
      }
      if (st->common.json()) {
        v1::ListJobsResponse all;
        for (const auto& j : jobs) *all.add_jobs() = j;
        std::cout << to_json(all) << "\n";
      } else {
        print_job_list(std::cout, jobs);
      }
      return kExitOk;
    });
  });
}

// A command on one job: `mesoshock NAME ID` with the common flags; body(connection, flags,
// id) prints and returns the exit code. With local_body, a local run's id (l-...) is answered
// from the local database (--db, default MESOSHOCK_LOCAL_DB) by local_body(job, flags).
using JobCommandBody = std::function<int(Connection&, const Common&, const std::string&)>;
using LocalJobBody = std::function<int(const v1::Job&, const Common&)>;
void add_job_command(CLI::App& app, CliContext& ctx, const std::string& name,
                     const std::string& help, JobCommandBody body, LocalJobBody local_body = {}) {
  struct State {
    Common common;
    std::string id, db;
  };
  auto st = std::make_shared<State>();
  auto* sub = app.add_subcommand(name, help);
  sub->add_option("id", st->id, "job id (l-...: a local run of mesoshock run)")->required();
  if (local_body) {
    sub->add_option("--db", st->db,
                    "local database of l-... ids (default $MESOSHOCK_LOCAL_DB or "
                    "~/.local/share/mesoshock/local.db)");
  }
  add_common(sub, st->common);
  sub->callback([st, &ctx, body = std::move(body), local_body = std::move(local_body)] {
    run_guarded(ctx, [&]() -> int {
      if (!service::is_valid_utf8(st->id)) throw std::invalid_argument("id must be valid UTF-8");
      if (is_local_job_id(st->id)) {
        if (!local_body) {
          throw std::invalid_argument(st->id +
                                      " is a local run (mesoshock run): it has no server "
                                      "job to act on");
        }
        return local_body(local_job(st->id, st->db), st->common);
      }
      auto conn = connect(st->common);
      return body(*conn, st->common, st->id);
    });
  });
}

int print_job(const v1::Job& job, const Common& common) {
  if (common.json()) {
    std::cout << to_json(job) << "\n";
  } else {
    print_job_table(std::cout, job);
  }
  return kExitOk;
}

int cancel_job(Connection& conn, const Common& common, const std::string& id) {
  v1::CancelJobRequest req;
  req.set_id(id);
  v1::Job job;
  auto c = conn.context();
  conn.check(conn.stub().CancelJob(c.get(), req, &job), "cancel " + id);
  if (common.json()) {
    std::cout << to_json(job) << "\n";
  } else {
    std::cout << job.id() << " " << state_text(job.state()) << "\n";
  }
  return kExitOk;
}

int show_job(Connection& conn, const Common& common, const std::string& id) {
  return print_job(get_job(conn, id), common);
}

int print_result(const v1::Job& job, const Common& common) {
  if (job.state() != v1::JOB_STATE_SUCCEEDED) {
    std::string msg = "job " + job.id() + " is " + state_text(job.state());
    if (!job.error().empty()) msg += ": " + job.error();
    if (job.state() == v1::JOB_STATE_QUEUED || job.state() == v1::JOB_STATE_RUNNING) {
      msg += "; no result yet (mesoshock watch " + job.id() + ")";
    }
    throw RemoteError(kExitJobFailed, msg);
  }
  if (common.json()) {
    std::cout << to_json(job.result()) << "\n";
  } else {
    print_result_table(std::cout, job.result());
  }
  return kExitOk;
}

int job_result(Connection& conn, const Common& common, const std::string& id) {
  return print_result(get_job(conn, id), common);
}

void add_profiles(CLI::App& app, CliContext& ctx) {
  struct State {
    ConnectionFlags conn;
    std::string id, format, out;
  };
  auto st = std::make_shared<State>();
  auto* sub = app.add_subcommand("profiles", "a job's profile frames as CSV or JSON");
  sub->add_option("id", st->id, "job id")->required();
  add_output_flag(sub, st->format, {"csv", "json"});
  sub->add_option("--out", st->out, "write to this file instead of stdout");
  add_connection_flags(sub, st->conn);
  sub->callback([st, &ctx] {
    run_guarded(ctx, [&]() -> int {
      auto conn = remote::connect(st->conn);
      v1::GetProfilesRequest req;
      req.set_id(st->id);
      auto c = conn->context(120);
      auto reader = conn->stub().GetProfiles(c.get(), req);
      std::vector<v1::ProfileFrame> frames;
      v1::ProfileFrame f;
      while (reader->Read(&f)) frames.push_back(f);
      conn->check(reader->Finish(), "profiles " + st->id);
      const std::string& format = st->format;
      std::ofstream file;
      if (!st->out.empty()) {
        file.open(st->out);
        if (!file) throw std::invalid_argument("cannot write " + st->out);
      }
      std::ostream& out = st->out.empty() ? std::cout : file;
      if (format == "json") {
        write_profiles_json(out, frames);
      } else {
        write_profiles_csv(out, frames);
      }
      if (!st->out.empty()) {
        std::cerr << "mesoshock: " << frames.size() << " frames written to " << st->out << "\n";
      }
      return kExitOk;
    });
  });
}

}  // namespace

void add_remote_commands(CLI::App& app, CliContext& ctx) {
  add_submit(app, ctx);
  add_watch(app, ctx);
  add_list(app, ctx);
  add_job_command(app, ctx, "show", "a job: its spec, state, times and result summary", show_job,
                  print_job);
  add_job_command(app, ctx, "cancel", "cancel a queued or running job", cancel_job);
  add_job_command(app, ctx, "result", "the result of a finished job (exit 1 if it failed)",
                  job_result, print_result);
  add_profiles(app, ctx);
}

}  // namespace mesoshock::cli
