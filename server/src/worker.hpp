#pragma once
// `mesoshock worker RUN_DIR`: runs one job outside the server (in a Slurm batch job) from the
// files of its run directory (job_files.hpp), with the same job runner as the server's pool.
// Progress and every profile frame are appended to events.<N>.bin as they come (N: Slurm's
// restart count, so a requeued run starts a file of its own); the fields file and then the
// result are written atomically. SIGTERM (scancel, a requeue, the time limit) stops the engine
// at its next step and leaves no result.
#include <iosfwd>
#include <string>

namespace mesoshock::service {

// Exit status of the worker: 0 the result is written (or was already), 1 the job failed and
// error.txt says why, 2 the run directory is unusable, 143 stopped by SIGTERM.
int run_worker(const std::string& run_dir, std::ostream& err);

}  // namespace mesoshock::service
