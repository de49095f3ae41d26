// The job worker run by a Slurm batch job. See worker.hpp.
#include "worker.hpp"

#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <limits>
#include <ostream>

#include "hdf5_provenance.hpp"
#include "job_files.hpp"
#include "job_runner.hpp"
#include "mesoshock/output.hpp"
#include "spec.hpp"

namespace mesoshock::service {
namespace {

// Set from the SIGTERM handler: a lock-free atomic store, safe in a signal handler.
CancelToken g_cancel;

extern "C" void on_sigterm(int) {
  g_cancel.cancel();
}

// Progress (at most every quarter second) and every frame, appended to the events file.
class FileObserver : public RunObserver {
 public:
  FileObserver(EventWriter& out, double rho_solid) : out_(out), rho_solid_(rho_solid) {}
  void on_progress(const Progress& p) override {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(250) && p.fraction < 1.0) return;
    last_ = now;
    v1::WatchEvent ev;
    *ev.mutable_progress() = progress_to_proto(p);
    out_.write(ev);
  }
  void on_frame(const ProfileFrame& f) override {
    v1::WatchEvent ev;
    *ev.mutable_frame() = frame_to_proto(f, rho_solid_);
    out_.write(ev);
    ++frames_;
  }
  int frames() const { return frames_; }

 private:
  EventWriter& out_;
  double rho_solid_;
  std::chrono::steady_clock::time_point last_{};
  int frames_ = 0;
};

int fail(const JobFiles& files, const std::string& why, std::ostream& err) {
  err << "mesoshock worker: job " << files.id << " failed: " << why << "\n";
  try {
    write_file_atomically(files.error(), why);
  } catch (const std::exception& e) {
    err << "mesoshock worker: " << e.what() << "\n";
    return 2;
  }
  return 1;
}

}  // namespace

int run_worker(const std::string& run_dir, std::ostream& err) {
  JobFiles files;
  try {
    files = job_files_of_run_dir(run_dir);
  } catch (const std::exception& e) {
    err << "mesoshock worker: " << e.what() << "\n";
    return 2;
  }
  // A batch job requeued after its run had written the result has nothing left to do.
  if (read_whole_file(files.result())) return 0;
  struct sigaction sa {};
  sa.sa_handler = on_sigterm;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);

  int run = 0;
  if (const char* r = std::getenv("SLURM_RESTART_COUNT"); r && *r) run = std::atoi(r);
  EngineJob job;
  v1::JobSpec spec;
  try {
    const auto text = read_whole_file(files.spec());
    if (!text) {
      err << "mesoshock worker: no spec file " << files.spec() << "\n";
      return 2;
    }
    // The server checked the spec against its limits when it was submitted; the worker runs
    // what it was given.
    SpecLimits limits;
    limits.max_cells = std::numeric_limits<double>::max();
    spec = spec_from_json(*text);
    job = spec_to_engine(spec, limits);
  } catch (const std::exception& e) {
    return fail(files, e.what(), err);
  }

  try {
    EventWriter events(files.events(run));
    FileObserver observer(events, frame_density(job));
    EngineRunOutput out = run_engine_job(job, &observer, &g_cancel);
    if (out.cancelled) {
      err << "mesoshock worker: job " << files.id << " stopped by SIGTERM\n";
      return 143;
    }
    if (!out.error.empty()) return fail(files, out.error, err);
    // Frames the engine returned but did not report through the observer.
    if (observer.frames() == 0) {
      for (const auto& f : out.frames) {
        v1::WatchEvent ev;
        *ev.mutable_frame() = frame_to_proto(f, frame_density(job));
        events.write(ev);
      }
    }
    try {
      write_hdf5(files.fields(), out.snapshots, out.frames, hdf5_provenance(spec, job));
    } catch (const std::exception& e) {
      return fail(files,
                  std::string("the run finished but its fields file could not be written, so "
                              "no result is kept: ") +
                      e.what(),
                  err);
    }
    std::string bytes;
    out.result.SerializeToString(&bytes);
    write_file_atomically(files.result(), bytes);
  } catch (const std::exception& e) {
    err << "mesoshock worker: job " << files.id << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace mesoshock::service
