// Local runs read back from their database. See local_jobs.hpp.
#include "local_jobs.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace mesoshock::cli {
namespace {

namespace fs = std::filesystem;

// Opens an existing local database only: reading must not leave an empty one behind.
service::Store open_existing(const std::string& db_arg) {
  const std::string db = db_arg.empty() ? default_local_db() : db_arg;
  if (!fs::is_regular_file(db)) {
    throw std::invalid_argument("no local database at " + db +
                                " (mesoshock run records there; --db or MESOSHOCK_LOCAL_DB "
                                "name another)");
  }
  return service::Store(db);
}

}  // namespace

service::SchedulerOptions local_scheduler_options(const std::string& db, int workers,
                                                  bool write_hdf5) {
  service::SchedulerOptions so;
  so.workers = workers;
  const std::filesystem::path parent = std::filesystem::path(db).parent_path();
  so.data_dir = parent.empty() ? "." : parent.string();
  so.adopt_stored_jobs = false;
  so.id_prefix = "l-";
  so.write_hdf5 = write_hdf5;
  return so;
}

std::string default_local_db() {
  if (const char* e = std::getenv("MESOSHOCK_LOCAL_DB"); e && *e) return e;
  fs::path base;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && *x)
    base = x;
  else if (const char* h = std::getenv("HOME"); h && *h)
    base = fs::path(h) / ".local" / "share";
  else
    base = fs::temp_directory_path();
  return (base / "mesoshock" / "local.db").string();
}

bool is_local_job_id(const std::string& id) {
  return id.rfind("l-", 0) == 0;
}

v1::Job local_job(const std::string& id, const std::string& db) {
  service::Store store = open_existing(db);
  const auto r = store.get(id);
  if (!r) {
    throw std::invalid_argument("no local run " + id + " in " +
                                (db.empty() ? default_local_db() : db));
  }
  return service::job_to_proto(*r);
}

std::vector<v1::ProfileFrame> local_frames(const std::string& id, const std::string& db) {
  service::Store store = open_existing(db);
  std::vector<v1::ProfileFrame> out;
  for (auto& f : store.frames(id)) out.push_back(std::move(f.frame));
  return out;
}

std::vector<v1::Job> local_jobs(const service::JobFilter& filter, const std::string& db) {
  service::Store store = open_existing(db);
  std::vector<v1::Job> out;
  for (const auto& r : store.list(filter)) out.push_back(service::job_to_proto(r));
  return out;
}

}  // namespace mesoshock::cli
