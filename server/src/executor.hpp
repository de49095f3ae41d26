#pragma once
// Where the scheduler's jobs run. The scheduler keeps the queue, the store, the joins, the
// result cache and the disk-space state; an executor takes the next job when it has room
// (Scheduler::take_next), runs it, and reports its progress, frames and end back through the
// scheduler's executor calls. Two implementations: the local pool (the default: worker threads
// in the server process, local_pool.hpp) and Slurm (one batch job per job,
// slurm_executor.hpp).
#include <string>
#include <vector>

#include "store.hpp"

namespace mesoshock::service {

class Scheduler;

class Executor {
 public:
  virtual ~Executor() = default;
  virtual std::string name() const = 0;
  // Jobs it runs at once (the local pool's workers), or may have submitted at once (Slurm).
  virtual int slots() const = 0;
  // Called once at start-up, before any job starts, with the jobs the store says are running
  // (left so by a server that stopped): it keeps those it still runs and returns the ids of the
  // others, which go back to the queue.
  virtual std::vector<std::string> reattach(Scheduler& s,
                                            const std::vector<JobRecord>& running) = 0;
  // Starts its threads; they take jobs with s.take_next() until it returns nothing.
  virtual void start(Scheduler& s) = 0;
  // A running job is cancelled by request: its cancel token is already set; the executor stops
  // it and records the end (Scheduler::end_cancelled) or leaves that to the run it stops.
  virtual void cancel(const std::string& id) = 0;
  // Whether a running job outlives the server process (and is re-attached at the next start)
  // rather than being stopped and requeued at shutdown.
  virtual bool jobs_outlive_server() const = 0;
  // Joins its threads; called after take_next has started returning nothing.
  virtual void stop() = 0;
};

}  // namespace mesoshock::service
