// Server configuration layers. See config.hpp.
#include "config.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace mesoshock::service {

const std::vector<ConfigKey>& config_keys() {
  static const std::vector<ConfigKey> keys = {
      {"listen", "address to listen on, HOST:PORT (port 0: any free port, printed)", false},
      {"data-dir", "directory of the database and the per-job HDF5 files", false},
      {"db", "SQLite database file (default: DATA_DIR/mesoshock.db)", false},
      {"workers", "jobs run at once (0: one per hardware thread)", false},
      {"token-file", "file holding the bearer token every call must present", false},
      {"tls-cert", "PEM certificate chain for TLS", false},
      {"tls-key", "PEM private key for TLS", false},
      {"insecure-allow-remote", "allow a non-loopback address without TLS and a token", true},
      {"on-shutdown",
       "on SIGTERM/SIGINT: requeue (cancel running jobs, run them after restart) "
       "or finish (let them finish)",
       false},
      {"max-queued", "queued jobs above which submissions are refused", false},
      {"max-cells", "estimated mesh cells above which a job is refused", false},
      {"max-cell-updates",
       "estimated cost (mesh cells x time steps) above which a job is refused (0: no limit)",
       false},
      {"rate-limit", "submissions per second per client address (0: unlimited)", false},
      {"rate-burst", "submissions a client may make at once before the rate applies", false},
      {"max-message-bytes", "largest request or response message", false},
      {"stats-interval", "seconds between statistics log lines (0: none)", false},
      {"progress-interval", "seconds between progress writes to the database per job", false},
      {"paused", "accept and store jobs but start none", true},
      {"executor", "where jobs run: local (this server's workers) or slurm (batch jobs)", false},
      {"slurm-partition", "slurm: the partition batch jobs go to (required with slurm)", false},
      {"slurm-account", "slurm: the account batch jobs are charged to", false},
      {"slurm-option",
       "slurm: extra sbatch options, e.g. --qos=normal (repeatable; in a file or the "
       "environment, separated by spaces)",
       false},
      {"slurm-worker",
       "slurm: the mesoshock binary batch jobs run, at a path the nodes see (default: the "
       "one installed beside mesoshock-server)",
       false},
      {"slurm-time-margin", "slurm: time limit = this x the job's estimated run time", false},
      {"slurm-time-limit", "slurm: time limit in minutes for every job (0: derived)", false},
      {"slurm-mem", "slurm: memory limit in MB for every job (0: derived from its mesh)", false},
      {"slurm-max-retries",
       "slurm: times a job is run again after its batch job failed without a result", false},
      {"slurm-max-submitted", "slurm: batch jobs in Slurm at once", false},
      {"slurm-poll-min", "slurm: seconds between squeue calls while jobs change", false},
      {"slurm-poll-max", "slurm: seconds between squeue calls at most (backed off)", false},
  };
  return keys;
}

namespace {

std::string normalise_key(std::string k) {
  std::replace(k.begin(), k.end(), '_', '-');
  std::transform(k.begin(), k.end(), k.begin(), [](unsigned char c) { return std::tolower(c); });
  return k;
}

bool known_key(const std::string& k) {
  for (const auto& c : config_keys()) {
    if (k == c.key) return true;
  }
  return false;
}

std::string known_keys_text() {
  std::string out;
  for (const auto& c : config_keys()) {
    if (!out.empty()) out += ", ";
    out += c.key;
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::map<std::string, std::string> parse_config_text(const std::string& text,
                                                     const std::string& origin) {
  std::map<std::string, std::string> out;
  const std::string t = trim(text);
  if (!t.empty() && t.front() == '{') {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(t);
    } catch (const std::exception& e) {
      throw ConfigError(origin + ": not valid JSON: " + e.what());
    }
    for (const auto& [k, v] : j.items()) {
      const std::string key = normalise_key(k);
      if (!known_key(key)) {
        throw ConfigError(origin + ": unknown key '" + k + "' (known: " + known_keys_text() + ")");
      }
      if (v.is_string()) {
        out[key] = v.get<std::string>();
      } else if (v.is_boolean()) {
        out[key] = v.get<bool>() ? "true" : "false";
      } else if (v.is_number()) {
        out[key] = v.dump();
      } else {
        throw ConfigError(origin + ": key '" + k + "' must be a string, number or boolean");
      }
    }
    return out;
  }
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string l = trim(line);
    if (l.empty() || l.front() == '#') continue;
    const auto eq = l.find('=');
    if (eq == std::string::npos) {
      throw ConfigError(origin + ":" + std::to_string(n) + ": expected key=value (got '" + l +
                        "')");
    }
    const std::string key = normalise_key(trim(l.substr(0, eq)));
    if (!known_key(key)) {
      throw ConfigError(origin + ":" + std::to_string(n) + ": unknown key '" + key +
                        "' (known: " + known_keys_text() + ")");
    }
    std::string value = trim(l.substr(eq + 1));
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
      value = value.substr(1, value.size() - 2);
    }
    out[key] = value;
  }
  return out;
}

std::map<std::string, std::string> read_config_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("cannot read config file " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_config_text(ss.str(), path);
}

std::map<std::string, std::string> env_layer(
    const std::function<const char*(const char*)>& getenv_fn) {
  std::map<std::string, std::string> out;
  for (const auto& c : config_keys()) {
    std::string name = std::string("MESOSHOCK_") + c.key;
    std::replace(name.begin(), name.end(), '-', '_');
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char ch) { return std::toupper(ch); });
    if (const char* v = getenv_fn(name.c_str()); v != nullptr && *v != '\0') out[c.key] = v;
  }
  return out;
}

namespace {

struct Layered {
  const std::map<std::string, std::string>& flags;
  const std::map<std::string, std::string>& env;
  const std::map<std::string, std::string>& file;

  // The value and where it came from, or nullptr when no layer sets the key.
  const std::string* get(const std::string& key, std::string* source) const {
    if (auto it = flags.find(key); it != flags.end()) {
      *source = "--" + key;
      return &it->second;
    }
    if (auto it = env.find(key); it != env.end()) {
      std::string name = "MESOSHOCK_" + key;
      std::replace(name.begin(), name.end(), '-', '_');
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char ch) { return std::toupper(ch); });
      *source = name;
      return &it->second;
    }
    if (auto it = file.find(key); it != file.end()) {
      *source = "config key " + key;
      return &it->second;
    }
    return nullptr;
  }

  void str(const std::string& key, std::string* out) const {
    std::string src;
    if (const auto* v = get(key, &src)) *out = *v;
  }

  void boolean(const std::string& key, bool* out) const {
    std::string src;
    const auto* v = get(key, &src);
    if (!v) return;
    std::string s = *v;
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    if (s == "true" || s == "1" || s == "yes" || s == "on") {
      *out = true;
    } else if (s == "false" || s == "0" || s == "no" || s == "off") {
      *out = false;
    } else {
      throw ConfigError(src + " must be true or false (got '" + *v + "')");
    }
  }

  void number(const std::string& key, double lo, double hi, double* out) const {
    std::string src;
    const auto* v = get(key, &src);
    if (!v) return;
    double d = 0;
    size_t used = 0;
    try {
      d = std::stod(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->size() || !std::isfinite(d) || d < lo || d > hi) {
      std::ostringstream os;
      os << src << " must be a number in [" << lo << ", " << hi << "] (got '" << *v << "')";
      throw ConfigError(os.str());
    }
    *out = d;
  }

  void integer(const std::string& key, long long lo, long long hi, long long* out) const {
    std::string src;
    const auto* v = get(key, &src);
    if (!v) return;
    long long n = 0;
    size_t used = 0;
    try {
      n = std::stoll(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v->size() || n < lo || n > hi) {
      throw ConfigError(src + " must be an integer in [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "] (got '" + *v + "')");
    }
    *out = n;
  }
};

}  // namespace

ServerConfig resolve_config(const std::map<std::string, std::string>& flags,
                            const std::map<std::string, std::string>& env,
                            const std::map<std::string, std::string>& file) {
  const Layered L{flags, env, file};
  ServerConfig c;
  L.str("listen", &c.listen);
  L.str("data-dir", &c.data_dir);
  L.str("db", &c.db);
  long long workers = c.workers;
  L.integer("workers", 0, 1024, &workers);
  c.workers = static_cast<int>(workers);
  L.str("token-file", &c.token_file);
  L.str("tls-cert", &c.tls_cert);
  L.str("tls-key", &c.tls_key);
  L.boolean("insecure-allow-remote", &c.insecure_allow_remote);
  L.str("on-shutdown", &c.on_shutdown);
  if (c.on_shutdown != "requeue" && c.on_shutdown != "finish") {
    std::string src;
    L.get("on-shutdown", &src);
    throw ConfigError(src + " must be requeue or finish (got '" + c.on_shutdown + "')");
  }
  L.integer("max-queued", 1, 100000000, &c.max_queued);
  L.number("max-cells", 1, 1e12, &c.max_cells);
  L.number("max-cell-updates", 0, 1e18, &c.max_cell_updates);
  L.number("rate-limit", 0, 1e9, &c.rate_limit);
  L.number("rate-burst", 1, 1e9, &c.rate_burst);
  L.integer("max-message-bytes", 1024, 1LL << 30, &c.max_message_bytes);
  L.number("stats-interval", 0, 86400, &c.stats_interval_s);
  L.number("progress-interval", 0, 3600, &c.progress_interval_s);
  L.boolean("paused", &c.paused);
  L.str("executor", &c.executor);
  if (c.executor != "local" && c.executor != "slurm") {
    std::string src;
    L.get("executor", &src);
    throw ConfigError(src + " must be local or slurm (got '" + c.executor + "')");
  }
  L.str("slurm-partition", &c.slurm_partition);
  L.str("slurm-account", &c.slurm_account);
  {
    std::string opts;
    L.str("slurm-option", &opts);
    std::istringstream words(opts);
    for (std::string w; words >> w;) c.slurm_options.push_back(w);
  }
  L.str("slurm-worker", &c.slurm_worker);
  L.number("slurm-time-margin", 1, 1000, &c.slurm_time_margin);
  L.integer("slurm-time-limit", 0, 525600, &c.slurm_time_limit_min);
  L.integer("slurm-mem", 0, 1LL << 32, &c.slurm_mem_mb);
  L.integer("slurm-max-retries", 0, 100, &c.slurm_max_retries);
  L.integer("slurm-max-submitted", 1, 1000000, &c.slurm_max_submitted);
  L.number("slurm-poll-min", 0.1, 3600, &c.slurm_poll_min_s);
  L.number("slurm-poll-max", 0.1, 3600, &c.slurm_poll_max_s);
  if (c.slurm_poll_max_s < c.slurm_poll_min_s) {
    throw ConfigError("slurm-poll-max must be at least slurm-poll-min (got " +
                      std::to_string(c.slurm_poll_max_s) + " < " +
                      std::to_string(c.slurm_poll_min_s) + ")");
  }
  if (c.executor == "slurm" && c.slurm_partition.empty()) {
    throw ConfigError(
        "executor slurm needs slurm-partition: the partition its batch jobs go to "
        "(--slurm-partition P)");
  }
  if (c.listen.empty()) throw ConfigError("listen must not be empty");
  if (c.data_dir.empty()) throw ConfigError("data-dir must not be empty");
  if (c.db.empty()) c.db = c.data_dir + "/mesoshock.db";
  if (c.tls_cert.empty() != c.tls_key.empty()) {
    throw ConfigError("tls-cert and tls-key go together: give both or neither");
  }
  return c;
}

namespace {

bool loopback_sockaddr(const sockaddr* a) {
  if (a->sa_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(a);
    return (ntohl(in->sin_addr.s_addr) >> 24) == 127;  // 127.0.0.0/8
  }
  if (a->sa_family == AF_INET6) {
    const auto& b = reinterpret_cast<const sockaddr_in6*>(a)->sin6_addr;
    if (IN6_IS_ADDR_LOOPBACK(&b)) return true;
    return IN6_IS_ADDR_V4MAPPED(&b) && b.s6_addr[12] == 127;  // ::ffff:127.x.y.z
  }
  return false;
}

std::string sockaddr_text(const sockaddr* a, socklen_t len) {
  char host[NI_MAXHOST];
  if (getnameinfo(a, len, host, sizeof host, nullptr, 0, NI_NUMERICHOST) != 0) return "?";
  return host;
}

}  // namespace

ListenAddressCheck check_listen_address(const std::string& listen) {
  ListenAddressCheck out;
  if (listen.rfind("unix:", 0) == 0 || listen.rfind("unix-abstract:", 0) == 0) {
    out.loopback = true;
    return out;
  }
  std::string hostport = listen;
  for (const char* scheme : {"ipv4:", "ipv6:", "dns:///", "dns:"}) {
    if (hostport.rfind(scheme, 0) == 0) {
      hostport = hostport.substr(std::string(scheme).size());
      break;
    }
  }
  std::string host;
  if (!hostport.empty() && hostport.front() == '[') {
    const auto close = hostport.find(']');
    if (close == std::string::npos) {
      out.detail = "the address " + listen + " has no closing ']'";
      return out;
    }
    host = hostport.substr(1, close - 1);
  } else {
    const auto colon = hostport.rfind(':');
    host = colon == std::string::npos ? hostport : hostport.substr(0, colon);
  }
  if (host.empty()) {
    out.detail = "an empty host means every interface";
    return out;
  }
  // The decision is made on the addresses the name stands for, not on how it is spelt: a
  // name that merely begins "127." may resolve anywhere, or nowhere.
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &res);
  if (rc != 0) {
    out.detail = "the host " + host + " does not resolve (" + gai_strerror(rc) + ")";
    return out;
  }
  out.loopback = true;
  for (const addrinfo* a = res; a != nullptr; a = a->ai_next) {
    out.addresses.push_back(sockaddr_text(a->ai_addr, a->ai_addrlen));
    if (!loopback_sockaddr(a->ai_addr)) out.loopback = false;
  }
  freeaddrinfo(res);
  if (out.addresses.empty()) out.loopback = false;
  if (!out.loopback) {
    std::string list;
    for (const auto& x : out.addresses) list += (list.empty() ? "" : ", ") + x;
    out.detail = "the host " + host + " resolves to " + list + ", not only loopback addresses";
  }
  return out;
}

bool is_loopback_address(const std::string& listen) {
  return check_listen_address(listen).loopback;
}

}  // namespace mesoshock::service
