#pragma once
// The files through which a job run outside the server process (a Slurm batch job running
// `mesoshock worker`) and the server talk, all in the job's run directory on the data
// directory the nodes share:
//
//   DATA_DIR/jobs/<id>.run/spec.json        the JobSpec (protobuf JSON), written by the server
//   DATA_DIR/jobs/<id>.run/events.<N>.bin   progress and profile frames of run N (0 first, N =
//                                           Slurm's restart count), appended by the worker
//   DATA_DIR/jobs/<id>.run/result.pb        the JobResult, written last (write, then rename)
//   DATA_DIR/jobs/<id>.run/error.txt        why the run failed, when the engine refused it
//   DATA_DIR/jobs/<id>.h5 (+ .xdmf)         the fields, as for a job of the local pool
//
// Every file the server reads whole is written under a temporary name and renamed, so it is
// either absent or complete. The events file is a sequence of records, each a 4-byte
// little-endian length and a serialised v1::WatchEvent; a reader takes complete records only.
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "mesoshock/v1/mesoshock.pb.h"

namespace mesoshock::service {

struct JobFiles {
  std::string jobs_dir;  // DATA_DIR/jobs
  std::string id;

  std::string run_dir() const;
  std::string spec() const;
  std::string events(int run) const;
  std::string result() const;
  std::string error() const;
  std::string fields() const;        // DATA_DIR/jobs/<id>.h5
  std::string slurm_output() const;  // Slurm's stdout and stderr (%j: the batch job id)
};

// The files of the job whose run directory this is (…/jobs/<id>.run).
JobFiles job_files_of_run_dir(const std::string& run_dir);

// Writes `bytes` to path through path.tmp and a rename (fsync'd). Throws std::system_error.
void write_file_atomically(const std::string& path, const std::string& bytes);
// The whole file, or nullopt when it does not exist. Throws std::runtime_error when unreadable.
std::optional<std::string> read_whole_file(const std::string& path);

// The highest run number N with an events.<N>.bin in the run directory, -1 when none.
int latest_events_run(const JobFiles& files);

// Appends events to a file (created empty at open), each record flushed at once.
class EventWriter {
 public:
  explicit EventWriter(const std::string& path);
  ~EventWriter();
  EventWriter(const EventWriter&) = delete;
  EventWriter& operator=(const EventWriter&) = delete;
  void write(const v1::WatchEvent& event);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

// Reads the complete records appended to an events file since the last call.
class EventTailer {
 public:
  explicit EventTailer(std::string path) : path_(std::move(path)) {}
  std::vector<v1::WatchEvent> read_new();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::int64_t offset_ = 0;
};

}  // namespace mesoshock::service
