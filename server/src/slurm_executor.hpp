#pragma once
// The Slurm executor (mesoshock-server --executor slurm): every job becomes one batch job that
// runs `mesoshock worker DATA_DIR/jobs/<id>.run` on a node sharing the data directory
// (job_files.hpp is what they exchange). The server stays the front door: the store, the queue
// and the watchers are as for the local pool.
//
// Submission: sbatch --parsable, the job named ms-<job id>, with a time and memory limit from
// the job's cost estimate and a margin (slurm_limits), --requeue, and the extra options given.
// Jobs ready together (a campaign) go in as one job array, ms-array-<first job id>, of at most
// MaxArraySize tasks and within slurm-max-submitted, its limits the largest of its jobs'.
// sbatch refusing the job (a bad partition, account or limit) fails it with Slurm's message; a
// controller that does not answer leaves it queued and submission backs off.
//
// Watching: the run directories are read every half second (progress and frames for watch, the
// result or error files, taken once); Slurm's view comes from one squeue call for all the
// server's batch jobs, spaced from slurm-poll-min doubling to slurm-poll-max while nothing
// changes: never a poll per job. One it no longer lists is looked up alone: in sacct (its final
// State and ExitCode) where the cluster keeps accounting, else with scontrol show job (within
// MinJobAge), else it is taken as gone.
//
// Failures: a batch job that Slurm requeues (NODE_FAIL, preemption, scontrol requeue) keeps its
// id; its run starts a new events file and the job's progress and frames start again, the job
// still counted once and its result taken once. A batch job that ends without a result for a
// reason a new run may cure (node failure, a killed worker) is submitted again, at most
// slurm-max-retries times, excluding a node it failed on twice; one that hit its time or memory
// limit, or was cancelled outside mesoshock, fails with the reason. `mesoshock cancel` runs
// scancel. Across a server restart the batch jobs keep running and are found again by the id in
// the jobs table (or by name, when the server stopped between sbatch and recording the id), so
// none is submitted twice; its retries so far and the nodes it failed on are in the store too
// (Store::slurm_retries), so the bound and the exclusions hold across the restart.
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cost_estimate.hpp"
#include "executor.hpp"
#include "job_files.hpp"
#include "spec.hpp"

namespace mesoshock::service {

struct SlurmOptions {
  std::string partition;
  std::string account;                     // empty: the user's default
  std::vector<std::string> extra_options;  // passed to sbatch as given, before the script
  std::string worker_binary;               // the mesoshock binary the batch jobs run
  double time_margin = 3.0;                // derived time limit = margin x estimated run time
  int time_limit_min = 0;                  // > 0: this limit for every job instead
  long long mem_mb = 0;                    // > 0: this memory limit for every job instead
  int max_retries = 3;                     // batch jobs submitted again after a failure
  int max_submitted = 1000;                // batch jobs in Slurm at once
  std::chrono::milliseconds poll_min{1000}, poll_max{30000};
  std::chrono::milliseconds files_interval{500};
  int node_failures_to_exclude = 2;
  // Jobs ready within this time of each other (a campaign's burst of submissions) go in as one
  // job array, of at most the cluster's MaxArraySize tasks.
  std::chrono::milliseconds array_gather{300};
};

// What a batch job asks Slurm for.
struct SlurmLimits {
  int minutes = 1;
  long long mem_mb = 0;
  int cpus = 1;
};

// Engine throughput and memory for the derived limits (docs/cluster.md, "Sizing"): a core of a
// cluster node is taken to do at least kSlurmCellUpdatesPerCoreSecond cell updates per second
// (about 1.0e6 measured on the 2-core test machine), a job to need kSlurmBytesPerCell per mesh
// cell (the solver state, frames and the fields written; measured near 300) twice over, above
// a base of kSlurmBaseBytes (the process, HDF5, the material library; measured near 21 MB).
inline constexpr double kSlurmCellUpdatesPerCoreSecond = 5.0e5;
inline constexpr double kSlurmBytesPerCell = 1024;
inline constexpr double kSlurmBaseBytes = 256.0 * 1024 * 1024;

SlurmLimits slurm_limits(const EngineJob& job, const CostEstimate& cost, const SlurmOptions& o);

// A batch job as Slurm's accounting (sacct) last recorded it.
struct SacctRecord {
  std::string state;      // the first word of State: "CANCELLED by 0" is CANCELLED
  std::string exit_code;  // "exit:signal", e.g. "0:9"
  std::string node;
  std::string reason;
};

// The record of `slurm_id` in the output of
//   sacct -n -P -X -j ID -o JobID,State,ExitCode,NodeList,Reason
// nullopt when it has no line for that id (accounting has not seen it yet).
std::optional<SacctRecord> parse_sacct(const std::string& out, const std::string& slurm_id);
// Whether sacct's failure says there is no accounting on this cluster at all (no slurmdbd):
// it is then not asked again.
bool sacct_accounting_absent(const std::string& message);

// Whether an sbatch or squeue failure is the controller not answering (try again later)
// rather than a refusal of the job.
bool slurm_unreachable_message(const std::string& message);

// At start-up: sbatch present (else throws std::runtime_error), the partition known to Slurm,
// the data directory on a filesystem the nodes can share. Logs what it finds.
void slurm_startup_checks(const SlurmOptions& o, const std::string& data_dir);

class SlurmExecutor final : public Executor {
 public:
  explicit SlurmExecutor(SlurmOptions options);
  ~SlurmExecutor() override;
  std::string name() const override { return "slurm"; }
  int slots() const override { return opt_.max_submitted; }
  std::vector<std::string> reattach(Scheduler& s, const std::vector<JobRecord>& running) override;
  void start(Scheduler& s) override;
  void cancel(const std::string& id) override;
  bool jobs_outlive_server() const override { return true; }
  void stop() override;

 private:
  struct Tracked {
    std::string slurm_id;           // empty: to be looked up by name (the server stopped midway)
    std::string state = "PENDING";  // as Slurm last said
    std::string node;               // where it last ran
    std::string exit_code;          // as scontrol or sacct gave it at the end ("0:9")
    SlurmLimits limits;
    double cell_updates = 0;
    int run = -1;  // events file being read
    std::unique_ptr<EventTailer> tailer;
    int frames = 0;
    bool reattached = false;
    int submissions = 1;
    std::map<std::string, int> node_failures;
    std::vector<std::string> history;                  // earlier batch jobs: "123 NODE_FAIL on n1"
    std::chrono::steady_clock::time_point ended_at{};  // first seen ended without files
  };
  enum class Submit { kOk, kUnreachable, kRefused };

  void submit_loop();
  void files_loop();
  // sbatch for the job; fills slurm_id or message.
  // A job ready to be submitted: started (Scheduler::begin_run), its run directory written.
  struct Ready {
    std::string id;
    std::shared_ptr<Tracked> tracked;
  };
  std::optional<Ready> make_ready(const std::string& id);
  void submit_one(Ready& r);
  void submit_array(std::vector<Ready>& batch);
  // What became of a submission: handled the same for one job and an array.
  void submitted(const std::vector<Ready>& jobs, Submit outcome,
                 const std::vector<std::string>& slurm_ids, const std::string& message);
  // sbatch options common to one job and an array: partition, account, limits, exclusions.
  std::vector<std::string> sbatch_options(const Tracked& t) const;
  Submit run_sbatch(std::vector<std::string> argv, std::string* slurm_id, std::string* message);
  // sbatch for one job (its run directory's job.sh); fills slurm_id or message.
  Submit sbatch(const std::string& id, const Tracked& t, std::string* slurm_id,
                std::string* message);
  void prepare_run_dir(const std::string& id, const v1::JobSpec& spec);
  // Reads new events and the end files of one job; true when the job ended (it is forgotten).
  bool read_files(const std::string& id, Tracked& t);
  void poll();
  void batch_job_ended(const std::string& id, Tracked& t);
  // A batch job squeue no longer lists, from accounting; nullopt where there is none (told
  // once in the log) or it has no record yet.
  std::optional<SacctRecord> sacct_record(const std::string& slurm_id);
  // Records its submissions, earlier batch jobs and failures per node in the store, which a
  // restarted server reads back (reattach).
  void save_retries(const std::string& id, const Tracked& t);
  // Removes the job from the tracked ones; false when it was not there (cancelled meanwhile).
  bool forget(const std::string& id);
  JobFiles files(const std::string& id) const;

  SlurmOptions opt_;
  Scheduler* s_ = nullptr;
  std::mutex mu_;  // tracked_, stopping_, next_poll_, poll_interval_
  std::condition_variable cv_;
  std::map<std::string, std::shared_ptr<Tracked>> tracked_;
  bool stopping_ = false;
  std::chrono::steady_clock::time_point next_poll_{};
  std::chrono::milliseconds poll_interval_{0};
  bool unreachable_ = false;              // squeue failed at the last poll
  std::chrono::milliseconds backoff_{0};  // before the next submission, after Slurm was away
  int max_array_size_ = 1001;             // the cluster's MaxArraySize (Slurm's default)
  bool accounting_absent_ = false;        // sacct said the cluster keeps no accounting
  std::thread submit_thread_, files_thread_;
};

}  // namespace mesoshock::service
