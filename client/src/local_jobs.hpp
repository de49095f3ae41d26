#pragma once
// Local runs: `mesoshock run` records each in a SQLite database with the server's schema under
// an id "l-" + 12 hex digits (its scheduler's ids, SchedulerOptions::id_prefix). show, result and
// list --db read them back here, and any other command given an id can ask whether it is local and
// fetch it the same way.
#include <string>
#include <vector>

#include "mesoshock/v1/mesoshock.pb.h"
#include "queue.hpp"
#include "store.hpp"

namespace mesoshock::cli {

// $MESOSHOCK_LOCAL_DB, else $XDG_DATA_HOME/mesoshock/local.db, else
// ~/.local/share/mesoshock/local.db.
std::string default_local_db();
// Whether `id` names a local run ("l-" prefix): it is read from a local database, not a server.
bool is_local_job_id(const std::string& id);

// The local run `id` from `db` (default_local_db() when empty) as the API's Job. Throws
// std::invalid_argument naming the database when it does not exist or holds no such run.
v1::Job local_job(const std::string& id, const std::string& db = "");
// The profile frames of the local run `id`, in order.
std::vector<v1::ProfileFrame> local_frames(const std::string& id, const std::string& db = "");
// The scheduler of local runs on the job database `db`: `workers` at once, ids "l-...", its
// data directory beside the database, and no taking over of the queued or running jobs another
// process left there (a server requeues those; a local command must not).
service::SchedulerOptions local_scheduler_options(const std::string& db, int workers,
                                                  bool write_hdf5);
// The local runs of `db` that pass `filter`, newest first.
std::vector<v1::Job> local_jobs(const service::JobFilter& filter, const std::string& db = "");

}  // namespace mesoshock::cli
