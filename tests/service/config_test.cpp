// Server configuration: precedence flag > environment > config file > default, both file
// formats, errors that name the key and its source, and the loopback test behind the refusal
// to serve a remote address insecurely.
#include "config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "temp_dir.hpp"

namespace mesoshock::service {
namespace {

using Layer = std::map<std::string, std::string>;

TEST(ConfigTest, DefaultsWhenNothingIsGiven) {
  const ServerConfig c = resolve_config({}, {}, {});
  EXPECT_EQ(c.listen, "127.0.0.1:50051");
  EXPECT_EQ(c.data_dir, "./mesoshock-data");
  EXPECT_EQ(c.db, "./mesoshock-data/mesoshock.db");  // the database lives in the data dir
  EXPECT_EQ(c.workers, 0);
  EXPECT_EQ(c.on_shutdown, "requeue");
  EXPECT_EQ(c.max_queued, 10000);
  EXPECT_EQ(c.max_cells, 4.0e6);
  EXPECT_EQ(c.max_message_bytes, 4 * 1024 * 1024);
}

// The cost limit: a default (about a day of one core, docs/service.md), the config-file key and
// the flag, 0 for no limit, and a bad value refused with the key and the range named.
TEST(ConfigTest, MaxCellUpdatesComesFromTheFileOrTheFlag) {
  EXPECT_EQ(resolve_config({}, {}, {}).max_cell_updates, 2.0e11);
  const Layer file = parse_config_text("max-cell-updates = 5e9\n", "server.conf");
  EXPECT_EQ(resolve_config({}, {}, file).max_cell_updates, 5e9);
  EXPECT_EQ(resolve_config({{"max-cell-updates", "0"}}, {}, file).max_cell_updates, 0.0);
  try {
    resolve_config({{"max-cell-updates", "-1"}}, {}, {});
    FAIL() << "a negative limit must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--max-cell-updates must be a number in [0, 1e+18]"),
              std::string::npos)
        << e.what();
  }
}

TEST(ConfigTest, FlagBeatsEnvironmentBeatsFileBeatsDefault) {
  const Layer file = {
      {"listen", "127.0.0.1:1"}, {"workers", "3"}, {"data-dir", "/f"}, {"db", "/f/x.db"}};
  const Layer env = {{"listen", "127.0.0.1:2"}, {"workers", "5"}};
  const Layer flags = {{"listen", "127.0.0.1:3"}};
  const ServerConfig c = resolve_config(flags, env, file);
  EXPECT_EQ(c.listen, "127.0.0.1:3");  // flag over env and file
  EXPECT_EQ(c.workers, 5);             // env over file
  EXPECT_EQ(c.data_dir, "/f");         // file over default
  EXPECT_EQ(c.db, "/f/x.db");
  EXPECT_EQ(c.rate_limit, 50);  // default: no layer sets it
}

TEST(ConfigTest, EnvironmentVariablesAreMesoshockUpperCaseKeys) {
  const std::map<std::string, std::string> vars = {{"MESOSHOCK_DATA_DIR", "/d"},
                                                   {"MESOSHOCK_WORKERS", "7"},
                                                   {"MESOSHOCK_LISTEN", "127.0.0.1:9"},
                                                   {"MESOSHOCK_DB", "/d/c.db"},
                                                   {"UNRELATED", "x"}};
  const Layer env = env_layer([&](const char* n) -> const char* {
    auto it = vars.find(n);
    return it == vars.end() ? nullptr : it->second.c_str();
  });
  EXPECT_EQ(env.size(), 4u);
  EXPECT_EQ(env.at("data-dir"), "/d");
  EXPECT_EQ(env.at("workers"), "7");
  EXPECT_EQ(env.at("listen"), "127.0.0.1:9");
  EXPECT_EQ(env.at("db"), "/d/c.db");
}

TEST(ConfigTest, KeyValueAndJsonFilesReadAlike) {
  const Layer kv = parse_config_text(
      "# campaign server\nlisten = 127.0.0.1:7000\ndata_dir=\"/srv/m\"\n\nworkers=2\n", "kv");
  const Layer js = parse_config_text(
      R"({"listen": "127.0.0.1:7000", "data-dir": "/srv/m", "workers": 2})", "json");
  EXPECT_EQ(kv, js);  // '_' and '-' name the same key; numbers read as their text
  EXPECT_EQ(kv.at("data-dir"), "/srv/m");
  EXPECT_EQ(kv.at("workers"), "2");
}

TEST(ConfigTest, ReadsAFile) {
  test::TempDir dir;
  { std::ofstream(dir.file("server.conf")) << "workers=4\non-shutdown=finish\n"; }
  const ServerConfig c = resolve_config({}, {}, read_config_file(dir.file("server.conf")));
  EXPECT_EQ(c.workers, 4);
  EXPECT_EQ(c.on_shutdown, "finish");
  EXPECT_THROW(read_config_file(dir.file("missing.conf")), ConfigError);
}

TEST(ConfigTest, ErrorsNameTheKeyAndWhereItCameFrom) {
  auto message = [](const Layer& flags, const Layer& env, const Layer& file) {
    try {
      resolve_config(flags, env, file);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({{"workers", "many"}}, {}, {}),
            "--workers must be an integer in [0, 1024] (got 'many')");
  EXPECT_EQ(message({}, {{"workers", "-1"}}, {}),
            "MESOSHOCK_WORKERS must be an integer in [0, 1024] (got '-1')");
  EXPECT_EQ(message({}, {}, {{"on-shutdown", "panic"}}),
            "config key on-shutdown must be requeue or finish (got 'panic')");
  EXPECT_EQ(message({{"tls-cert", "c.pem"}}, {}, {}),
            "tls-cert and tls-key go together: give both or neither");
  EXPECT_THROW(parse_config_text("nonsense=1\n", "f"), ConfigError);
  EXPECT_THROW(parse_config_text("just words\n", "f"), ConfigError);
  EXPECT_THROW(parse_config_text("{\"workers\": [1]}", "f"), ConfigError);
}

// The Slurm executor's keys: the executor is local unless asked, slurm needs a partition, the
// extra sbatch options are split into words in the order given, and the bounds are named.
TEST(ConfigTest, SlurmExecutorKeys) {
  EXPECT_EQ(resolve_config({}, {}, {}).executor, "local");
  const ServerConfig c = resolve_config(
      {{"executor", "slurm"}, {"slurm-partition", "compute"}}, {},
      {{"slurm-option", "--qos=high  --constraint=avx2"}, {"slurm-time-margin", "4"}});
  EXPECT_EQ(c.executor, "slurm");
  EXPECT_EQ(c.slurm_partition, "compute");
  EXPECT_EQ(c.slurm_options, (std::vector<std::string>{"--qos=high", "--constraint=avx2"}));
  EXPECT_EQ(c.slurm_time_margin, 4.0);
  EXPECT_EQ(c.slurm_max_retries, 3);
  auto message = [](const Layer& flags) {
    try {
      resolve_config(flags, {}, {});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({{"executor", "pbs"}}), "--executor must be local or slurm (got 'pbs')");
  EXPECT_EQ(message({{"executor", "slurm"}}),
            "executor slurm needs slurm-partition: the partition its batch jobs go to "
            "(--slurm-partition P)");
  EXPECT_EQ(message({{"slurm-time-margin", "0.5"}}),
            "--slurm-time-margin must be a number in [1, 1000] (got '0.5')");
}

TEST(ConfigTest, LoopbackAddresses) {
  EXPECT_TRUE(is_loopback_address("127.0.0.1:50051"));
  EXPECT_TRUE(is_loopback_address("127.0.0.1:0"));
  EXPECT_TRUE(is_loopback_address("localhost:50051"));
  EXPECT_TRUE(is_loopback_address("[::1]:50051"));
  EXPECT_TRUE(is_loopback_address("unix:/tmp/mesoshock.sock"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0:50051"));
  EXPECT_FALSE(is_loopback_address("[::]:50051"));
  EXPECT_FALSE(is_loopback_address("10.1.2.3:50051"));
  EXPECT_FALSE(is_loopback_address("example.org:50051"));
}

}  // namespace
}  // namespace mesoshock::service
