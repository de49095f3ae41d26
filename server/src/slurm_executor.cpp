// The Slurm executor. See slurm_executor.hpp.
#include "slurm_executor.hpp"

#include <sys/stat.h>
#include <sys/vfs.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "log.hpp"
#include "queue.hpp"
#include "slurm_command.hpp"

namespace mesoshock::service {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// A batch job that has ended without the worker's files, seen again after this long (a file
// renamed on one node of a shared filesystem reaches the others with a delay).
constexpr auto kFilesGrace = std::chrono::seconds(5);

bool slurm_ended(const std::string& state) {
  static const std::set<std::string> ended = {
      "COMPLETED", "CANCELLED",     "FAILED",    "TIMEOUT",      "NODE_FAIL", "BOOT_FAIL",
      "DEADLINE",  "OUT_OF_MEMORY", "PREEMPTED", "SPECIAL_EXIT", "GONE"};
  return ended.count(state) > 0;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

// KEY=VALUE of `scontrol show job` output ("JobState=RUNNING Reason=None ...").
std::string scontrol_field(const std::string& text, const std::string& key) {
  const std::string k = key + "=";
  size_t at = 0;
  while ((at = text.find(k, at)) != std::string::npos) {
    if (at == 0 || text[at - 1] == ' ' || text[at - 1] == '\n') {
      const size_t b = at + k.size();
      const size_t e = text.find_first_of(" \n", b);
      return text.substr(b, e == std::string::npos ? std::string::npos : e - b);
    }
    at += k.size();
  }
  return "";
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : sep) + x;
  return out;
}

}  // namespace

SlurmLimits slurm_limits(const EngineJob& job, const CostEstimate& cost, const SlurmOptions& o) {
  SlurmLimits l;
  const int threads = job.kind == EngineJob::Kind::kScene    ? job.scene.threads
                      : job.kind == EngineJob::Kind::kPowder ? job.powder.threads
                                                             : 1;
  l.cpus = std::max(1, threads);
  if (o.time_limit_min > 0) {
    l.minutes = o.time_limit_min;
  } else {
    // The estimated run time with the margin, plus a minute for the process to start and write
    // its files; Slurm counts whole minutes.
    const double seconds = o.time_margin * cost.cell_updates / kSlurmCellUpdatesPerCoreSecond /
                           static_cast<double>(l.cpus);
    l.minutes = 1 + static_cast<int>(std::ceil(seconds / 60.0));
  }
  if (o.mem_mb > 0) {
    l.mem_mb = o.mem_mb;
  } else {
    const double bytes = kSlurmBaseBytes + 2.0 * kSlurmBytesPerCell * cost.cells;
    l.mem_mb = static_cast<long long>(std::ceil(bytes / (1024.0 * 1024.0)));
  }
  return l;
}

bool slurm_unreachable_message(const std::string& m) {
  for (const char* s :
       {"Unable to contact slurm controller", "Socket timed out", "Zero Bytes were transmitted",
        "Connection refused", "connect failure", "temporarily unavailable",
        "Slurm temporarily unable", "did not answer within", "Communication connection failure",
        "Unable to establish", "MaxSubmit", "submit limit"}) {
    if (m.find(s) != std::string::npos) return true;
  }
  return false;
}

void slurm_startup_checks(const SlurmOptions& o, const std::string& data_dir) {
  const CommandResult v = run_command({"sbatch", "--version"}, std::chrono::seconds(10));
  if (!v.started) {
    throw std::runtime_error("--executor slurm: sbatch cannot be run (" + v.message() +
                             "); install Slurm's client commands on this host (slurm-client)");
  }
  if (!v.ok()) {
    throw std::runtime_error("--executor slurm: sbatch --version failed: " + trim(v.message()) +
                             " (Slurm's configuration must be readable on this host: "
                             "/etc/slurm/slurm.conf, or SLURM_CONF)");
  }
  if (!fs::exists(o.worker_binary)) {
    throw std::runtime_error("--executor slurm: the worker binary " + o.worker_binary +
                             " does not exist (slurm-worker names the mesoshock binary the "
                             "batch jobs run)");
  }
  std::string extra;
  for (const auto& w : o.extra_options) extra += (extra.empty() ? "" : " ") + w;
  log_info("slurm_executor", {{"sbatch", trim(v.out)},
                              {"worker", o.worker_binary},
                              {"account", o.account},
                              {"sbatch_options", extra}});
  const CommandResult p =
      run_command({"scontrol", "show", "partition", o.partition}, std::chrono::seconds(10));
  if (p.ok()) {
    log_info("slurm_partition", {{"partition", o.partition},
                                 {"nodes", scontrol_field(p.out, "Nodes")},
                                 {"state", scontrol_field(p.out, "State")},
                                 {"max_time", scontrol_field(p.out, "MaxTime")}});
  } else {
    // The server serves anyway: Slurm may come up later; a partition it does not know fails
    // each job with sbatch's own message.
    log_error("slurm_partition", {{"partition", o.partition}, {"error", p.message()}});
  }
  struct statfs st {};
  const fs::path dir = fs::absolute(data_dir);
  if (statfs(dir.c_str(), &st) != 0) {
    log_warn("slurm_shared_data_dir",
             {{"data_dir", dir.string()},
              {"shared", "unknown"},
              {"note", "cannot check whether the compute nodes share the data directory"}});
    return;
  }
  static const std::map<long, const char*> shared = {
      {0x6969, "nfs"},        {0x0BD00BD0, "lustre"}, {0x47504653, "gpfs"},
      {0x19830326, "beegfs"}, {0x00C36400, "cephfs"}, {0xFF534D42, "cifs"},
      {0xFE534D42, "smb2"},   {0x013111A8, "ibrix"},  {0x6B414653, "afs"},
      {0x65735546, "fuse"},   {0x5346414F, "openafs"}};
  if (auto it = shared.find(static_cast<long>(st.f_type)); it != shared.end()) {
    log_info("slurm_shared_data_dir",
             {{"data_dir", dir.string()},
              {"filesystem", it->second},
              {"note",
               "a network filesystem: it must be mounted at this same path on every "
               "node of the partition"}});
  } else {
    std::ostringstream type;
    type << "0x" << std::hex << static_cast<unsigned long>(st.f_type);
    log_warn("slurm_shared_data_dir",
             {{"data_dir", dir.string()},
              {"filesystem", type.str()},
              {"note",
               "cannot check that the compute nodes share the data directory: it is "
               "on a local filesystem, which only a node on this host sees; batch "
               "jobs elsewhere fail with no spec file (docs/cluster.md)"}});
  }
}

std::optional<SacctRecord> parse_sacct(const std::string& out, const std::string& slurm_id) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cols;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, '|');) cols.push_back(trim(c));
    if (cols.size() < 3 || cols[0] != slurm_id) continue;
    SacctRecord r;
    r.state = cols[1].substr(0, cols[1].find(' '));
    r.exit_code = cols[2];
    if (cols.size() > 3 && cols[3] != "None assigned") r.node = cols[3];
    if (cols.size() > 4 && cols[4] != "None") r.reason = cols[4];
    if (r.state.empty()) return std::nullopt;
    return r;
  }
  return std::nullopt;
}

bool sacct_accounting_absent(const std::string& message) {
  // Slurm 22.05 without an accounting storage plugin; later versions word it the same.
  return message.find("accounting storage is disabled") != std::string::npos;
}

SlurmExecutor::SlurmExecutor(SlurmOptions options) : opt_(std::move(options)) {
  poll_interval_ = opt_.poll_min;
}

SlurmExecutor::~SlurmExecutor() {
  stop();
}

JobFiles SlurmExecutor::files(const std::string& id) const {
  return JobFiles{s_->jobs_dir(), id};
}

std::vector<std::string> SlurmExecutor::reattach(Scheduler& s,
                                                 const std::vector<JobRecord>& running) {
  s_ = &s;
  std::lock_guard lock(mu_);
  for (const auto& r : running) {
    auto t = std::make_shared<Tracked>();
    t->slurm_id = r.slurm_job_id;
    t->reattached = true;
    // The retries so far count on: the bound and the exclusions hold across the restart.
    try {
      if (auto retries = s.store().slurm_retries(r.id)) {
        t->submissions = std::max(1, retries->submissions);
        t->history = std::move(retries->history);
        t->node_failures = std::move(retries->node_failures);
      }
    } catch (const std::exception& e) {
      log_warn("slurm_retries_unreadable", {{"job", r.id}, {"error", e.what()}});
    }
    try {
      const EngineJob job = spec_to_engine(r.spec, s.options().limits);
      const CostEstimate cost = estimate_cost(job);
      t->limits = slurm_limits(job, cost, opt_);
      t->cell_updates = cost.cell_updates;
    } catch (const std::exception&) {
    }
    tracked_[r.id] = t;
    s.adopt_running(r);
    log_info("slurm_reattach",
             {{"job", r.id},
              {"slurm_job_id", r.slurm_job_id.empty() ? "unknown (by name)" : r.slurm_job_id}});
  }
  next_poll_ = Clock::now();  // the first poll finds them in Slurm
  return {};
}

void SlurmExecutor::start(Scheduler& s) {
  s_ = &s;
  const CommandResult c = run_command({"scontrol", "show", "config"}, std::chrono::seconds(10));
  std::istringstream in(c.out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    try {
      if (eq != std::string::npos) max_array_size_ = std::max(1, std::stoi(line.substr(eq + 1)));
    } catch (const std::exception&) {
    }
  }
  log_info("slurm_arrays", {{"max_array_size", std::to_string(max_array_size_)},
                            {"source", c.ok() ? "scontrol show config" : "Slurm's default"}});
  submit_thread_ = std::thread([this] { submit_loop(); });
  files_thread_ = std::thread([this] { files_loop(); });
}

void SlurmExecutor::stop() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (submit_thread_.joinable()) submit_thread_.join();
  if (files_thread_.joinable()) files_thread_.join();
}

void SlurmExecutor::save_retries(const std::string& id, const Tracked& t) {
  SlurmRetries r;
  r.submissions = t.submissions;
  r.history = t.history;
  r.node_failures = t.node_failures;
  s_->store().set_slurm_retries(id, r);
}

bool SlurmExecutor::forget(const std::string& id) {
  bool was = false;
  {
    std::lock_guard lock(mu_);
    was = tracked_.erase(id) > 0;
  }
  cv_.notify_all();  // room for the submit loop
  return was;
}

void SlurmExecutor::prepare_run_dir(const std::string& id, const v1::JobSpec& spec) {
  const JobFiles f = files(id);
  fs::create_directories(f.run_dir());
  // A result already there (a run whose end the server had no room to record) is kept: the
  // next look at the files takes it. Events and errors of earlier runs go.
  std::error_code ec;
  fs::remove(f.error(), ec);
  fs::remove(fs::path(f.run_dir()) / "array", ec);
  for (int n = 0; n <= std::max(0, latest_events_run(f)); ++n) fs::remove(f.events(n), ec);
  write_file_atomically(f.spec(), spec_to_json(spec));
  const std::string script = "#!/bin/sh\n# mesoshock job " + id + "\nexec " +
                             shell_quote(opt_.worker_binary) + " worker " +
                             shell_quote(f.run_dir()) + "\n";
  const std::string path = (fs::path(f.run_dir()) / "job.sh").string();
  write_file_atomically(path, script);
  ::chmod(path.c_str(), 0755);
}

std::vector<std::string> SlurmExecutor::sbatch_options(const Tracked& t) const {
  std::vector<std::string> argv = {"--partition=" + opt_.partition,
                                   "--nodes=1",
                                   "--ntasks=1",
                                   "--cpus-per-task=" + std::to_string(t.limits.cpus),
                                   "--time=" + std::to_string(t.limits.minutes),
                                   "--mem=" + std::to_string(t.limits.mem_mb) + "M",
                                   "--requeue",
                                   "--open-mode=append"};
  if (!opt_.account.empty()) argv.push_back("--account=" + opt_.account);
  std::vector<std::string> excluded;
  for (const auto& [node, n] : t.node_failures) {
    if (n >= opt_.node_failures_to_exclude) excluded.push_back(node);
  }
  if (!excluded.empty()) argv.push_back("--exclude=" + join(excluded, ","));
  for (const auto& o : opt_.extra_options) argv.push_back(o);
  return argv;
}

SlurmExecutor::Submit SlurmExecutor::run_sbatch(std::vector<std::string> argv,
                                                std::string* slurm_id, std::string* message) {
  const CommandResult r = run_command(argv);
  if (r.ok()) {
    std::string out = trim(r.out);
    if (auto semi = out.find(';'); semi != std::string::npos) out = out.substr(0, semi);
    if (!out.empty() && std::all_of(out.begin(), out.end(), ::isdigit)) {
      *slurm_id = out;
      return Submit::kOk;
    }
    *message = "sbatch printed no job id (got '" + trim(r.out) + "')";
    return Submit::kRefused;
  }
  *message = trim(r.message());
  return slurm_unreachable_message(*message) ? Submit::kUnreachable : Submit::kRefused;
}

SlurmExecutor::Submit SlurmExecutor::sbatch(const std::string& id, const Tracked& t,
                                            std::string* slurm_id, std::string* message) {
  const JobFiles f = files(id);
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=ms-" + id,
                                   "--output=" + f.slurm_output(), "--chdir=" + f.run_dir()};
  for (auto& o : sbatch_options(t)) argv.push_back(std::move(o));
  argv.push_back((fs::path(f.run_dir()) / "job.sh").string());
  return run_sbatch(std::move(argv), slurm_id, message);
}

std::optional<SlurmExecutor::Ready> SlurmExecutor::make_ready(const std::string& id) {
  auto start = s_->begin_run(id);
  if (!start) return std::nullopt;
  Ready r{id, std::make_shared<Tracked>()};
  r.tracked->limits = slurm_limits(start->job, start->cost, opt_);
  r.tracked->cell_updates = start->cost.cell_updates;
  try {
    prepare_run_dir(id, start->record.spec);
  } catch (const std::exception& e) {
    s_->end_failed(id, std::string("cannot prepare its run directory: ") + e.what());
    return std::nullopt;
  }
  if (s_->cancel_requested(id)) {
    s_->end_cancelled(id, "cancelled by request");
    return std::nullopt;
  }
  return r;
}

void SlurmExecutor::submit_loop() {
  for (;;) {
    int room = 0;
    {
      std::unique_lock lock(mu_);
      cv_.wait_for(lock, backoff_, [&] { return stopping_; });
      cv_.wait(lock,
               [&] { return stopping_ || static_cast<int>(tracked_.size()) < opt_.max_submitted; });
      if (stopping_) return;
      room = opt_.max_submitted - static_cast<int>(tracked_.size());
    }
    const auto first = s_->take_next();
    if (!first) return;
    std::vector<Ready> batch;
    if (auto r = make_ready(*first)) batch.push_back(std::move(*r));
    // A campaign arrives as a burst of submissions: the rest of it is waited for briefly, to
    // go in with the first as one job array.
    const auto until = Clock::now() + opt_.array_gather;
    const size_t cap = static_cast<size_t>(std::max(1, std::min(room, max_array_size_)));
    while (batch.size() < cap) {
      if (auto next = s_->try_take_next()) {
        if (auto r = make_ready(*next)) batch.push_back(std::move(*r));
        continue;
      }
      if (Clock::now() >= until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (batch.size() == 1) {
      submit_one(batch.front());
    } else if (batch.size() > 1) {
      submit_array(batch);
    }
  }
}

void SlurmExecutor::submit_one(Ready& r) {
  std::string slurm_id, message;
  const Submit outcome = sbatch(r.id, *r.tracked, &slurm_id, &message);
  submitted({r}, outcome, {slurm_id}, message);
}

void SlurmExecutor::submit_array(std::vector<Ready>& batch) {
  // One array for the batch, its limits the largest of its jobs'. Task i runs the job on line
  // i + 1 of the list; each run directory names its array and task, so that a server stopped
  // before it recorded the ids finds the tasks again by the array's name.
  const std::string first = batch.front().id;
  const fs::path dir = fs::path(s_->jobs_dir()) / "arrays";
  Tracked limits;
  std::string list;
  std::string message;
  try {
    fs::create_directories(dir);
    for (size_t i = 0; i < batch.size(); ++i) {
      const Tracked& t = *batch[i].tracked;
      limits.limits.minutes = std::max(limits.limits.minutes, t.limits.minutes);
      limits.limits.mem_mb = std::max(limits.limits.mem_mb, t.limits.mem_mb);
      limits.limits.cpus = std::max(limits.limits.cpus, t.limits.cpus);
      const JobFiles f = files(batch[i].id);
      list += f.run_dir() + "\n";
      write_file_atomically((fs::path(f.run_dir()) / "array").string(),
                            first + " " + std::to_string(i) + "\n");
    }
    const std::string list_path = (dir / (first + ".list")).string();
    write_file_atomically(list_path, list);
    const std::string script_path = (dir / (first + ".sh")).string();
    write_file_atomically(script_path, "#!/bin/sh\n# mesoshock job array " + first +
                                           ": task i runs the job of line i + 1 of the list\n"
                                           "dir=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " +
                                           shell_quote(list_path) + ")\nexec " +
                                           shell_quote(opt_.worker_binary) + " worker \"$dir\"\n");
    ::chmod(script_path.c_str(), 0755);
    std::vector<std::string> argv = {"sbatch",
                                     "--parsable",
                                     "--job-name=ms-array-" + first,
                                     "--array=0-" + std::to_string(batch.size() - 1),
                                     "--output=" + (dir / (first + "-%a.out")).string(),
                                     "--chdir=" + s_->jobs_dir()};
    for (auto& o : sbatch_options(limits)) argv.push_back(std::move(o));
    argv.push_back(script_path);
    std::string array_id;
    const Submit outcome = run_sbatch(std::move(argv), &array_id, &message);
    std::vector<std::string> ids;
    for (size_t i = 0; i < batch.size(); ++i) ids.push_back(array_id + "_" + std::to_string(i));
    submitted(batch, outcome, ids, message);
  } catch (const std::exception& e) {
    submitted(batch, Submit::kRefused, {}, std::string("cannot write the job array: ") + e.what());
  }
}

void SlurmExecutor::submitted(const std::vector<Ready>& jobs, Submit outcome,
                              const std::vector<std::string>& slurm_ids,
                              const std::string& message) {
  if (outcome == Submit::kUnreachable) {
    for (const auto& r : jobs) {
      log_warn("slurm_submit", {{"job", r.id}, {"error", message}, {"state", "queued"}});
      s_->end_requeued(r.id, "queued again: Slurm did not take the job (" + message + ")");
    }
    std::lock_guard lock(mu_);
    backoff_ = std::min(std::max(backoff_ * 2, opt_.poll_min), opt_.poll_max);
    return;
  }
  {
    std::lock_guard lock(mu_);
    backoff_ = std::chrono::milliseconds(0);
  }
  if (outcome == Submit::kRefused) {
    for (const auto& r : jobs) s_->end_failed(r.id, "Slurm refused the batch job: " + message);
    return;
  }
  for (size_t i = 0; i < jobs.size(); ++i) {
    const Ready& r = jobs[i];
    r.tracked->slurm_id = slurm_ids[i];
    try {
      s_->store().set_slurm_job_id(r.id, slurm_ids[i], now_iso());
      save_retries(r.id, *r.tracked);
    } catch (const std::exception& e) {
      // Found again by its name after a restart; the poll records it.
      log_error("slurm_record_id",
                {{"job", r.id}, {"slurm_job_id", slurm_ids[i]}, {"error", e.what()}});
    }
    log_info("slurm_submitted", {{"job", r.id},
                                 {"slurm_job_id", slurm_ids[i]},
                                 {"time_min", std::to_string(r.tracked->limits.minutes)},
                                 {"mem_mb", std::to_string(r.tracked->limits.mem_mb)}});
    {
      std::lock_guard lock(mu_);
      tracked_[r.id] = r.tracked;
      poll_interval_ = opt_.poll_min;
      next_poll_ = std::min(next_poll_, Clock::now() + opt_.poll_min);
    }
    s_->report_progress(r.id, v1::Progress());
    if (s_->cancel_requested(r.id)) cancel(r.id);
  }
}

void SlurmExecutor::cancel(const std::string& id) {
  std::shared_ptr<Tracked> t;
  {
    std::lock_guard lock(mu_);
    auto it = tracked_.find(id);
    if (it == tracked_.end()) return;  // being submitted: the submit loop sees the token
    t = it->second;
    tracked_.erase(it);
  }
  cv_.notify_all();
  std::string message = "cancelled by request";
  if (!t->slurm_id.empty()) {
    const CommandResult r = run_command({"scancel", t->slurm_id});
    if (r.ok()) {
      message += "; Slurm batch job " + t->slurm_id + " cancelled";
    } else {
      // Its result, should it still come, is not taken: the job has ended.
      message += "; scancel " + t->slurm_id + " failed: " + trim(r.message());
      log_warn("slurm_scancel",
               {{"job", id}, {"slurm_job_id", t->slurm_id}, {"error", r.message()}});
    }
  }
  s_->end_cancelled(id, message);
}

bool SlurmExecutor::read_files(const std::string& id, Tracked& t) {
  const JobFiles f = files(id);
  const int latest = latest_events_run(f);
  if (latest > t.run) {
    if (t.run >= 0 || t.reattached) {
      s_->restart_run(id, t.reattached && t.run < 0
                              ? "re-attached to Slurm batch job " + t.slurm_id +
                                    " after a server restart; progress and frames read again"
                              : "Slurm requeued batch job " + t.slurm_id + " (restart " +
                                    std::to_string(latest) + "): the run starts again");
    }
    t.run = latest;
    t.frames = 0;
    t.tailer = std::make_unique<EventTailer>(f.events(latest));
    if (latest > opt_.max_retries) {
      if (!forget(id)) return true;
      run_command({"scancel", t.slurm_id});
      s_->end_failed(id, "Slurm requeued its batch job " + t.slurm_id + " " +
                             std::to_string(latest) + " times (at most " +
                             std::to_string(opt_.max_retries) + "); see " + f.run_dir());
      return true;
    }
  }
  auto read_events = [&] {
    if (!t.tailer) return;
    for (auto& ev : t.tailer->read_new()) {
      if (ev.has_progress()) s_->report_progress(id, ev.progress());
      if (ev.has_frame()) s_->report_frame(id, t.frames++, ev.frame());
    }
  };
  read_events();
  if (auto bytes = read_whole_file(f.result())) {
    // The worker wrote its last events before the result: those that came after the read
    // above are read now, so every frame is stored before the job is recorded succeeded.
    if (latest_events_run(f) > t.run) return false;  // a newer run: read from its start
    read_events();
    v1::JobResult result;
    if (!result.ParseFromString(*bytes)) {
      if (!forget(id)) return true;
      s_->end_failed(id, "the result file " + f.result() + " is not readable");
      return true;
    }
    if (!forget(id)) return true;
    std::error_code ec;
    const std::string h5 = fs::exists(f.fields(), ec) ? f.fields() : std::string();
    s_->end_succeeded(id, result, h5);
    // Its frames are in the database now.
    for (int n = 0; n <= t.run; ++n) fs::remove(f.events(n), ec);
    return true;
  }
  if (auto error = read_whole_file(f.error())) {
    if (!forget(id)) return true;
    s_->end_failed(id, *error);
    return true;
  }
  return false;
}

void SlurmExecutor::files_loop() {
  for (;;) {
    std::vector<std::pair<std::string, std::shared_ptr<Tracked>>> jobs;
    bool poll_due = false;
    {
      std::unique_lock lock(mu_);
      cv_.wait_for(lock, opt_.files_interval, [&] { return stopping_; });
      if (stopping_) return;
      jobs.assign(tracked_.begin(), tracked_.end());
      poll_due = !jobs.empty() && Clock::now() >= next_poll_;
    }
    for (auto& [id, t] : jobs) {
      try {
        if (s_->cancel_requested(id)) {
          cancel(id);
          continue;
        }
        read_files(id, *t);
      } catch (const std::exception& e) {
        log_warn("slurm_job_files", {{"job", id}, {"error", e.what()}});
      }
    }
    if (poll_due) poll();
  }
}

void SlurmExecutor::poll() {
  // One call for every batch job of this user; the server's are those named ms-<job id>.
  const CommandResult r =
      run_command({"squeue", "-h", "-a", "-r", "-t", "all", "--me", "-o", "%i|%T|%N|%r|%j"});
  std::vector<std::pair<std::string, std::shared_ptr<Tracked>>> jobs;
  {
    std::lock_guard lock(mu_);
    jobs.assign(tracked_.begin(), tracked_.end());
  }
  if (!r.ok()) {
    std::lock_guard lock(mu_);
    if (!unreachable_) {
      log_warn("slurm_unreachable", {{"error", trim(r.message())},
                                     {"tracked", std::to_string(jobs.size())},
                                     {"note", "jobs stay as they are; polling backs off"}});
    }
    unreachable_ = true;
    poll_interval_ = std::min(poll_interval_ * 2, opt_.poll_max);
    next_poll_ = Clock::now() + poll_interval_;
    return;
  }
  struct Row {
    std::string state, node, reason;
  };
  std::map<std::string, Row> by_id;
  std::map<std::string, std::string> id_by_name;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, '|')) cols.push_back(trim(c));
    if (cols.size() < 5) continue;
    by_id[cols[0]] = Row{cols[1], cols[2], cols[3]};
    // The newest batch job of a name (a resubmission has a higher id).
    id_by_name[cols[4]] = cols[0];
  }
  bool changed = false;
  for (auto& [id, t] : jobs) {
    std::string by_name_task;
    if (t->slurm_id.empty()) {
      // A job array's task: the run directory names the array and the task.
      std::string name = "ms-" + id, task;
      if (auto a = read_whole_file((fs::path(files(id).run_dir()) / "array").string())) {
        std::istringstream words(*a);
        std::string first;
        words >> first >> task;
        name = "ms-array-" + first;
      }
      auto it = id_by_name.find(name);
      if (it != id_by_name.end() && !task.empty()) {
        const std::string array_id = it->second.substr(0, it->second.find('_'));
        by_name_task = array_id + "_" + task;
      }
      if (it == id_by_name.end()) {
        // Slurm answered and has no batch job of this name: the server stopped before sbatch.
        if (!forget(id)) continue;
        s_->end_requeued(id, "queued again: the server stopped before it reached Slurm");
        changed = true;
        continue;
      }
      t->slurm_id = by_name_task.empty() ? it->second : by_name_task;
      s_->store().set_slurm_job_id(id, t->slurm_id, now_iso());
    }
    Row row;
    if (auto it = by_id.find(t->slurm_id); it != by_id.end()) {
      row = it->second;
    } else if (auto acct = sacct_record(t->slurm_id)) {
      // No longer listed (purged after MinJobAge, or Slurm's state was lost): accounting has
      // its final state.
      row = Row{acct->state, acct->node, acct->reason};
      t->exit_code = acct->exit_code;
    } else {
      // No accounting: ask the controller for it alone.
      const CommandResult one = run_command({"scontrol", "show", "job", t->slurm_id});
      if (one.ok()) {
        row = Row{scontrol_field(one.out, "JobState"), scontrol_field(one.out, "NodeList"),
                  scontrol_field(one.out, "Reason")};
        t->exit_code = scontrol_field(one.out, "ExitCode");
      } else if (one.started && one.message().find("Invalid job id") != std::string::npos) {
        row = Row{"GONE", "", "Slurm no longer knows the batch job"};
      } else {
        continue;  // Slurm did not answer: asked again at the next poll
      }
    }
    if (row.state != t->state) {
      changed = true;
      log_info("slurm_state", {{"job", id},
                               {"slurm_job_id", t->slurm_id},
                               {"state", row.state},
                               {"node", row.node},
                               {"reason", row.reason}});
      t->state = row.state;
      t->ended_at = {};
    }
    if (row.state == "RUNNING" && !row.node.empty() && row.node != "(null)") t->node = row.node;
    if (slurm_ended(row.state)) {
      // The files first: the worker writes its result before the batch job ends.
      if (read_files(id, *t)) continue;
      if (t->ended_at == Clock::time_point{}) {
        t->ended_at = Clock::now();
        continue;
      }
      if (Clock::now() - t->ended_at < kFilesGrace) continue;
      batch_job_ended(id, *t);
      changed = true;
    }
  }
  std::lock_guard lock(mu_);
  if (unreachable_) log_info("slurm_reachable", {});
  unreachable_ = false;
  poll_interval_ = changed ? opt_.poll_min : std::min(poll_interval_ * 2, opt_.poll_max);
  next_poll_ = Clock::now() + poll_interval_;
}

std::optional<SacctRecord> SlurmExecutor::sacct_record(const std::string& slurm_id) {
  if (accounting_absent_) return std::nullopt;
  const CommandResult r = run_command(
      {"sacct", "-n", "-P", "-X", "-j", slurm_id, "-o", "JobID,State,ExitCode,NodeList,Reason"});
  if (!r.ok()) {
    const std::string why = trim(r.message());
    if (!r.started || sacct_accounting_absent(why)) {
      accounting_absent_ = true;
      log_info("slurm_accounting",
               {{"available", "false"},
                {"reason", why},
                {"note", "ended batch jobs are looked up with scontrol show job only"}});
    } else {
      log_warn("slurm_sacct", {{"slurm_job_id", slurm_id}, {"error", why}});
    }
    return std::nullopt;
  }
  return parse_sacct(r.out, slurm_id);
}

void SlurmExecutor::batch_job_ended(const std::string& id, Tracked& t) {
  const JobFiles f = files(id);
  const std::string where =
      (t.node.empty() ? "" : " on " + t.node) +
      (t.exit_code.empty() || t.exit_code == "0:0" ? "" : ", exit code " + t.exit_code);
  const std::string job = "its batch job " + t.slurm_id;
  if (t.state == "TIMEOUT" || t.state == "DEADLINE") {
    if (!forget(id)) return;
    s_->end_failed(id, job + " reached its time limit of " + std::to_string(t.limits.minutes) +
                           " min" + where + " (Slurm state " + t.state +
                           "; the limit is the estimated run time of " +
                           format_number(t.cell_updates) +
                           " cell updates times slurm-time-margin, or slurm-time-limit)");
    return;
  }
  if (t.state == "OUT_OF_MEMORY") {
    if (!forget(id)) return;
    s_->end_failed(id, job + " ran out of its memory limit of " + std::to_string(t.limits.mem_mb) +
                           " MB" + where + " (raise slurm-mem)");
    return;
  }
  if (t.state == "CANCELLED") {
    if (!forget(id)) return;
    s_->end_failed(id, job + " was cancelled outside mesoshock" + where +
                           " (scancel or an administrator); submit the job again to run it");
    return;
  }
  {
    // Cancelled meanwhile: nothing is submitted for it again.
    std::lock_guard lock(mu_);
    if (!tracked_.count(id)) return;
  }
  // A node that failed, a worker killed or lost: another run may succeed, elsewhere.
  t.history.push_back(t.slurm_id + " " + t.state + where);
  if (!t.node.empty()) ++t.node_failures[t.node];
  if (t.submissions > opt_.max_retries) {
    if (!forget(id)) return;
    s_->end_failed(id, "no result after " + std::to_string(t.submissions) + " batch jobs (" +
                           join(t.history, ", ") + "); Slurm's output is in " + f.run_dir());
    return;
  }
  std::string slurm_id, message;
  Submit outcome = Submit::kRefused;
  try {
    prepare_run_dir(id, s_->store().get(id)->spec);
    outcome = sbatch(id, t, &slurm_id, &message);
  } catch (const std::exception& e) {
    message = e.what();
  }
  if (outcome == Submit::kUnreachable) {
    if (!forget(id)) return;
    s_->end_requeued(
        id, "queued again after " + t.history.back() + ": Slurm did not take it (" + message + ")");
    return;
  }
  if (outcome == Submit::kRefused) {
    if (!forget(id)) return;
    s_->end_failed(id, "Slurm refused the batch job submitted again after " + t.history.back() +
                           ": " + message);
    return;
  }
  const std::string previous = t.history.back();
  ++t.submissions;
  t.slurm_id = slurm_id;
  t.state = "PENDING";
  t.node.clear();
  t.exit_code.clear();
  t.run = -1;
  t.tailer.reset();
  t.reattached = false;
  t.ended_at = {};
  s_->store().set_slurm_job_id(id, slurm_id, now_iso());
  save_retries(id, t);
  s_->restart_run(id, "submitted again to Slurm as batch job " + slurm_id + " after " + previous);
}

}  // namespace mesoshock::service
