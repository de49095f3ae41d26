#pragma once
// Configuration of mesoshock-server. Every setting has one key (the long flag name without
// the dashes: listen, db, data-dir, workers, ...) and comes from, in order of precedence:
//   command-line flag  >  environment (MESOSHOCK_<KEY>, e.g. MESOSHOCK_DATA_DIR)  >
//   config file (--config FILE or MESOSHOCK_CONFIG: key=value lines or one JSON object)  >
//   built-in default.
// The layers are merged here rather than by CLI11 (which parses the flags): Debian's CLI11 2.1
// takes a value from its config file before the environment, the reverse of this order.
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mesoshock::service {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ServerConfig {
  std::string listen = "127.0.0.1:50051";
  std::string data_dir = "./mesoshock-data";
  std::string db;   // empty: <data-dir>/mesoshock.db
  int workers = 0;  // 0: hardware concurrency
  std::string token_file;
  std::string tls_cert, tls_key;
  bool insecure_allow_remote = false;
  std::string on_shutdown = "requeue";  // requeue | finish
  long long max_queued = 10000;
  double max_cells = 4.0e6;
  // Cells x steps per job: about a day of one core of the reference machine (docs/service.md,
  // "Cost limit", has the measurement).
  double max_cell_updates = 2.0e11;
  double rate_limit = 50;  // submissions per second per client address; 0: no limit
  double rate_burst = 200;
  long long max_message_bytes = 4 * 1024 * 1024;
  double stats_interval_s = 60;
  double progress_interval_s = 0.5;
  bool paused = false;
  // Where jobs run: "local" (the server's worker pool) or "slurm" (one batch job per job).
  std::string executor = "local";
  std::string slurm_partition;
  std::string slurm_account;
  std::vector<std::string> slurm_options;  // extra sbatch options, one word each
  std::string slurm_worker;                // the mesoshock binary batch jobs run (empty: found)
  double slurm_time_margin = 3.0;
  long long slurm_time_limit_min = 0;  // 0: derived from each job's cost estimate
  long long slurm_mem_mb = 0;          // 0: derived from each job's mesh size
  long long slurm_max_retries = 3;
  long long slurm_max_submitted = 1000;
  double slurm_poll_min_s = 1.0;
  double slurm_poll_max_s = 30.0;
};

// One description per key, in the order --help lists them.
struct ConfigKey {
  const char* key;
  const char* help;
  bool is_flag;  // boolean switch (true/false, 1/0, yes/no in files and env)
};
const std::vector<ConfigKey>& config_keys();

// key=value lines (# comments, blank lines) or a JSON object; keys may use '-' or '_'.
// Throws ConfigError naming the file, line and key.
std::map<std::string, std::string> parse_config_text(const std::string& text,
                                                     const std::string& origin);
std::map<std::string, std::string> read_config_file(const std::string& path);
// MESOSHOCK_<KEY> variables present in the environment, keyed by config key.
std::map<std::string, std::string> env_layer(
    const std::function<const char*(const char*)>& getenv_fn);

// Merges the layers (flags > env > file > defaults) and checks every value; throws
// ConfigError naming the key, its source and the allowed values.
ServerConfig resolve_config(const std::map<std::string, std::string>& flags,
                            const std::map<std::string, std::string>& env,
                            const std::map<std::string, std::string>& file);

// Whether a listen address serves loopback only: the host is resolved and every address it
// stands for must be in 127.0.0.0/8 or ::1 (unix: sockets are local too). A host that does
// not resolve, an empty host (every interface) or any other address is not loopback; detail
// then says why.
struct ListenAddressCheck {
  bool loopback = false;
  std::vector<std::string> addresses;  // numeric, as resolved
  std::string detail;
};
ListenAddressCheck check_listen_address(const std::string& listen);
bool is_loopback_address(const std::string& listen);

}  // namespace mesoshock::service
