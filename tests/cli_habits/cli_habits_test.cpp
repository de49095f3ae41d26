// The CLI's habits through the built binaries: --version, "did you mean", -o as the output
// format, JSON as programs read it (numbers, empty lists, one regime spelling), progress on
// stderr, the exit code of a refused connection, and the completion and man page against the
// commands the binary defines.
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <future>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "mesoshock/build_version.hpp"
#include "server_process.hpp"
#include "temp_dir.hpp"
#include "test_specs.hpp"

namespace mesoshock::test {
namespace {

class CliHabits : public ::testing::Test {
 protected:
  TempDir dir;
  std::string err() const { return dir.file("cli.err"); }
  // The client's stderr of the last command only.
  CliRun run(const std::string& args) {
    std::filesystem::remove(err());
    return cli(args, err());
  }
};

// The subcommands `mesoshock --help` lists (its "Subcommands:" section).
std::vector<std::string> subcommands_of_the_binary() {
  const CliRun help = cli("--help", "/dev/null");
  std::vector<std::string> out;
  std::istringstream in(help.out.substr(help.out.find("Subcommands:")));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"(^  ([a-z][a-z-]*)\s.*)"))) out.push_back(m[1]);
  }
  return out;
}

TEST_F(CliHabits, VersionNamesTheVersionCommitAndResultsRevision) {
  const CliRun c = run("--version");
  EXPECT_EQ(c.code, 0);
  EXPECT_EQ(c.out, version_text("mesoshock") + "\n");
  // The commit is git's at configure time (12 hex digits, +dirty) or "unknown" outside git.
  EXPECT_TRUE(
      std::regex_search(c.out, std::regex(R"(\(commit ([0-9a-f]{12}(\+dirty)?|unknown), )")))
      << c.out;
  EXPECT_NE(c.out.find("results revision " + std::to_string(kResultsRevision) + ")"),
            std::string::npos);
  const std::string server = std::string(MESOSHOCK_BINARY_DIR) + "/server/mesoshock-server";
  FILE* p = popen((server + " --version").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[256] = {};
  const size_t n = fread(buf, 1, sizeof buf - 1, p);
  EXPECT_EQ(WEXITSTATUS(pclose(p)), 0);
  EXPECT_EQ(std::string(buf, n), version_text("mesoshock-server") + "\n");
}

TEST_F(CliHabits, AMistypedCommandIsAnsweredWithTheNearestOnes) {
  const CliRun c = run("lsit --output json");
  EXPECT_EQ(c.code, 2);  // bad usage
  EXPECT_EQ(c.out, "");
  const std::string e = read_text(err());
  EXPECT_NE(e.find("unknown command 'lsit' for 'mesoshock'"), std::string::npos) << e;
  EXPECT_NE(e.find("Did you mean this?\n\tlist\n"), std::string::npos) << e;
  // Nothing close: no suggestion, still exit 2.
  EXPECT_EQ(run("zzzzzz").code, 2);
  EXPECT_EQ(read_text(err()).find("Did you mean"), std::string::npos);
}

TEST_F(CliHabits, DashOIsTheOutputFormatAndAnUnknownFormatWritesNothing) {
  const CliRun j = run("predict --material ni-alloy-1 --porosity 0.4 --velocity 0.75 -o json");
  ASSERT_EQ(j.code, 0) << read_text(err());
  // Table 10's dynamic row: the label as tables and SQL spell it.
  EXPECT_EQ(nlohmann::json::parse(j.out).at("regime"), "dynamic");
  const CliRun bad = run("predict --material ni-alloy-1 --porosity 0.4 --velocity 0.75 -o yaml");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.out, "");
  EXPECT_NE(read_text(err()).find("must be one of table, json (got 'yaml')"), std::string::npos)
      << read_text(err());
  // profiles: -o is csv|json; a file name given to -o is refused, and no file appears.
  const std::string file = dir.file("p.csv");
  const CliRun p = run("profiles j-0123456789ab --server 127.0.0.1:1 -o " + file);
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(read_text(err()).find("must be one of csv, json"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST_F(CliHabits, ARefusedConnectionIsExitThree) {
  // Port 1 on loopback refuses (nothing listens there unprivileged).
  const CliRun c = run("list --server 127.0.0.1:1");
  EXPECT_EQ(c.code, 3);
  EXPECT_NE(read_text(err()).find("Connection refused"), std::string::npos) << read_text(err());
}

TEST_F(CliHabits, JsonHasNumbersEmptyListsAndTheRegimeLabel) {
  ServerProcess server(
      {"--data-dir", dir.file("data"), "--db", dir.file("jobs.db"), "--workers", "1"},
      dir.file("server.log"));
  const std::string s = " --server " + server.address();
  const CliRun empty = run("list" + s + " -o json");
  ASSERT_EQ(empty.code, 0) << read_text(err());
  EXPECT_EQ(nlohmann::json::parse(empty.out), nlohmann::json::parse(R"({"jobs": []})"));

  // The demo's bed at the fast preset (a few seconds): Table 10's dynamic row.
  const CliRun sub = run("submit" + s +
                         " --material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88"
                         " --velocity 0.75 --fidelity fast --watch -o json");
  ASSERT_EQ(sub.code, 0) << read_text(err());
  // -o json streams one event per line; the last progress event says the run is done.
  double last_fraction = -1;
  std::istringstream lines(sub.out);
  std::string line;
  std::getline(lines, line);  // the submitted job
  while (std::getline(lines, line)) {
    const auto ev = nlohmann::json::parse(line);
    if (ev.contains("progress")) last_fraction = ev["progress"].value("fraction", 0.0);
  }
  EXPECT_EQ(last_fraction, 1.0);  // exactly: the engine's closing report

  const std::string id = nlohmann::json::parse(sub.out.substr(0, sub.out.find('\n'))).at("id");
  const auto job = nlohmann::json::parse(run("show " + id + s + " -o json").out);
  EXPECT_TRUE(job["result"]["stats"]["steps"].is_number_integer()) << job["result"]["stats"];
  EXPECT_GT(job["result"]["stats"]["steps"].get<std::int64_t>(), 10);
  EXPECT_TRUE(job["progress"]["steps"].is_number_integer());
  EXPECT_EQ(job["result"]["regime"], "dynamic");
  // The same word in the table and in the database column.
  const CliRun table = run("list" + s);
  EXPECT_NE(table.out.find(" dynamic "), std::string::npos) << table.out;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(dir.file("jobs.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "SELECT regime, json_extract(result_json, '$.regime') FROM jobs "
                               "WHERE id = ?1",
                               -1, &st, nullptr),
            SQLITE_OK);
  sqlite3_bind_text(st, 1, id.c_str(), -1, SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "dynamic");
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 1)), "dynamic");
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST_F(CliHabits, WatchKeepsStdoutForTheResult) {
  ServerProcess server({"--data-dir", dir.file("data"), "--workers", "1"}, dir.file("server.log"));
  const std::string s = " --server " + server.address();
  const CliRun sub =
      run("submit" + s + " --material stainless-steel --slab --cells 200 --velocity 1");
  ASSERT_EQ(sub.code, 0);
  const std::string id = sub.out.substr(0, sub.out.find('\n'));
  const CliRun w = run("watch " + id + s);
  ASSERT_EQ(w.code, 0) << read_text(err());
  // stdout: the result table only (no state lines, frames or progress); those go to stderr,
  // and without a terminal there is no bar (no carriage return) at all.
  EXPECT_EQ(w.out.rfind("regime", 0), 0u) << w.out;
  EXPECT_EQ(w.out.find("frame t="), std::string::npos) << w.out;
  EXPECT_EQ(w.out.find("progress"), std::string::npos) << w.out;
  const std::string e = read_text(err());
  EXPECT_NE(e.find("job " + id + " succeeded"), std::string::npos) << e;
  EXPECT_NE(e.find("frame t="), std::string::npos) << e;
  EXPECT_EQ(e.find('\r'), std::string::npos);
}

TEST_F(CliHabits, LocalRunsAreReadBackByTheirIds) {
  // A slab without --cells runs at the default 400 cells, is recorded under l-..., and show,
  // result and list --db read it back from that database; the HDF5 path is stored absolute.
  const std::string db = dir.file("local.db");
  const CliRun r = run("run --slab --material ni-alloy-1-fluid --velocity 1 --db " + db +
                       " --fields rel.h5 -o json");
  ASSERT_EQ(r.code, 0) << read_text(err());
  const auto out = nlohmann::json::parse(r.out);
  const std::string id = out.at("job_id");
  EXPECT_TRUE(std::regex_match(id, std::regex("l-[0-9a-f]{12}"))) << id;
  EXPECT_EQ(out["stats"]["cells"], 400);  // the default, one column of 400 cells
  std::filesystem::remove("rel.h5");
  std::filesystem::remove("rel.xdmf");

  const auto job = nlohmann::json::parse(run("show " + id + " --db " + db + " -o json").out);
  EXPECT_EQ(job["id"], id);
  EXPECT_EQ(job["state"], "JOB_STATE_SUCCEEDED");
  EXPECT_EQ(job["spec"]["cells"], 400);
  EXPECT_EQ(job["result"]["hdf5_path"], (std::filesystem::current_path() / "rel.h5").string());
  // Us = 4.65 + 1.445 km/s for the fluid variant of Table 1's alloy at 1 km/s; 2% as the solver.
  const auto res = nlohmann::json::parse(run("result " + id + " --db " + db + " -o json").out);
  EXPECT_NEAR(res.at("us_km_s").get<double>(), 6.095, 0.02 * 6.095);
  const auto list = nlohmann::json::parse(run("list --db " + db + " -o json").out);
  ASSERT_EQ(list["jobs"].size(), 1u);
  EXPECT_EQ(list["jobs"][0]["id"], id);
  // An unknown local id, and a database that does not exist, are bad input naming them.
  EXPECT_EQ(run("show l-000000000000 --db " + db).code, 2);
  EXPECT_NE(read_text(err()).find("no local run l-000000000000 in " + db), std::string::npos);
  EXPECT_EQ(run("show " + id + " --db " + dir.file("none.db")).code, 2);
  EXPECT_NE(read_text(err()).find("no local database at " + dir.file("none.db")),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.db")));  // reading creates nothing
}

// An output file whose directory does not exist is refused before the run, naming the flag: a
// mistyped path costs no run and leaves no record.
TEST_F(CliHabits, AnOutputPathWithNoDirectoryIsRefusedBeforeTheRun) {
  const std::string db = dir.file("local.db");
  const std::string missing = dir.file("no-such-dir");
  for (const std::string flag : {"--profiles", "--fields", "--png"}) {
    const CliRun r = run("run --slab --material ni-alloy-1-fluid --velocity 1 --db " + db + " " +
                         flag + " " + missing + "/out.x");
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_NE(read_text(err()).find(flag + ": cannot write " + missing + "/out.x: " + missing +
                                    " is not a directory"),
              std::string::npos)
        << read_text(err());
  }
  EXPECT_FALSE(std::filesystem::exists(db));  // nothing ran, so nothing was recorded
}

// One statement on a database file (the tests' stand-in for another process's run).
std::string sql_one(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
  std::string out;
  if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0))
    out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST_F(CliHabits, ALocalRunGoesThroughTheJobRunnerAndPlotsByItsId) {
  // The smallest powder bed (2 x 1 particles, 4 cells per diameter: well under a second).
  const std::string db = dir.file("local.db");
  const std::string bed =
      "run --material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88 --velocity 0.75 "
      "--particles-across 2 --particles-along 1 --cells-per-diameter 4 --db " +
      db;
  const CliRun first = run(bed + " --fields " + dir.file("bed.h5") + " -o json");
  ASSERT_EQ(first.code, 0) << read_text(err());
  const std::string id = nlohmann::json::parse(first.out).at("job_id");
  // The scheduler's record of a run: started once, the pool's event trail, frames stored.
  EXPECT_EQ(sql_one(db, "SELECT attempts FROM jobs WHERE id = '" + id + "'"), "1");
  EXPECT_EQ(sql_one(db,
                    "SELECT group_concat(state, ',') FROM (SELECT state FROM job_events "
                    "WHERE job_id = '" +
                        id + "' ORDER BY rowid)"),
            "queued,running,succeeded");
  EXPECT_NE(sql_one(db, "SELECT count(*) FROM profile_frames WHERE job_id = '" + id + "'"), "0");

  // plot takes the l-... id: frames from the database, the particle map from its fields file,
  // so the three figures and no note that the map is missing.
  const CliRun plot = run("plot " + id + " --db " + db + " --out " + dir.file("fig") + " -o json");
  ASSERT_EQ(plot.code, 0) << read_text(err());
  const auto figs = nlohmann::json::parse(plot.out);
  EXPECT_EQ(figs["id"], id);
  EXPECT_FALSE(figs.contains("particles_not_drawn")) << plot.out;
  ASSERT_GE(figs["figures"].size(), 3u);
  for (const auto& f : figs["figures"])
    EXPECT_GT(std::filesystem::file_size(f.get<std::string>()), 1000u) << f;

  // Another process's run in flight (its row says running): a second local run on the same
  // database leaves it alone; a server would requeue it, a local run must not.
  sql_one(db, "UPDATE jobs SET state = 'running', finished_at = NULL WHERE id = '" + id + "'");
  const CliRun second = run(bed + " -o json");
  ASSERT_EQ(second.code, 0) << read_text(err());
  const std::string id2 = nlohmann::json::parse(second.out).at("job_id");
  EXPECT_NE(id2, id);  // a run of its own, not the stored result
  EXPECT_EQ(sql_one(db, "SELECT state FROM jobs WHERE id = '" + id + "'"), "running");
  // Without a fields file the figures are drawn without the map, and the note says why.
  const auto bare = nlohmann::json::parse(
      run("plot " + id2 + " --db " + db + " --out " + dir.file("bare") + " -o json").out);
  EXPECT_NE(bare.value("particles_not_drawn", "").find("has no fields file"), std::string::npos);

  // A fields file that cannot be written fails the run as it fails a server's job: exit 1, the
  // row failed with the reason, no result kept. (Its directory exists, so the check before the
  // run passes; the name is taken by a directory, so the write fails.)
  std::filesystem::create_directories(dir.file("taken/f.h5"));
  const CliRun bad = run(bed + " --fields " + dir.file("taken/f.h5"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(read_text(err()).find("its fields file could not be written"), std::string::npos);
  EXPECT_EQ(sql_one(db,
                    "SELECT count(*) FROM jobs WHERE state = 'failed' AND error LIKE "
                    "'%fields file could not be written%' AND result_json IS NULL"),
            "1");
  // --no-record leaves the local database as it was.
  const std::string before = sql_one(db, "SELECT count(*) FROM jobs");
  ASSERT_EQ(run(bed + " --no-record -o json").code, 0);
  EXPECT_EQ(sql_one(db, "SELECT count(*) FROM jobs"), before);
}

TEST_F(CliHabits, AMissingDMinIsNamedAsTheFlag) {
  const CliRun r = run("run --material ni-alloy-1 --porosity 0.4 --velocity 0.75 --no-record");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(read_text(err()).find("--d-min is required for a powder bed"), std::string::npos)
      << read_text(err());
}

TEST_F(CliHabits, HealthAnswersForTheApiByName) {
  ServerProcess server({"--data-dir", dir.file("data"), "--workers", "1"}, dir.file("server.log"));
  EXPECT_EQ(health_status(server.channel(), "mesoshock.v1.Mesoshock"), 1);  // SERVING
  EXPECT_EQ(health_status(server.channel(), ""), 1);
  EXPECT_EQ(health_status(server.channel(), "no.such.Service"), -1);  // NOT_FOUND
}

TEST_F(CliHabits, CompletionAndManPageNameEveryCommand) {
  const auto commands = subcommands_of_the_binary();
  // Today's commands at least (a new one must be added to the man page to pass).
  for (const char* c : {"run", "submit", "watch", "list", "show", "campaign", "plot", "completion"})
    EXPECT_NE(std::find(commands.begin(), commands.end(), c), commands.end()) << c;
  const std::string bash = cli("completion bash", "/dev/null").out;
  const std::string zsh = cli("completion zsh", "/dev/null").out;
  const std::string man = read_text(std::string(MESOSHOCK_SOURCE_DIR) + "/deploy/man/mesoshock.1");
  std::smatch top;
  ASSERT_TRUE(std::regex_search(bash, top, std::regex(R"re(\["mesoshock"\]="([^"]*)")re")));
  std::set<std::string> bash_words;
  std::istringstream words(top[1].str());
  for (std::string w; words >> w;) bash_words.insert(w);
  for (const auto& c : commands) {
    EXPECT_TRUE(bash_words.count(c)) << c << " missing from the bash completion";
    EXPECT_NE(zsh.find("\n    '" + c + ":"), std::string::npos) << c << " missing from zsh";
    // Each command is an entry of its own: ".TP" then ".B name".
    EXPECT_NE(man.find(".TP\n.B " + c + "\n"), std::string::npos) << c << " missing from man";
  }
  for (const char* env : {"MESOSHOCK_SERVER", "MESOSHOCK_LOCAL_DB", "MESOSHOCK_TOKEN_FILE"})
    EXPECT_NE(man.find(".B " + std::string(env) + "\n"), std::string::npos) << env;
}

}  // namespace
}  // namespace mesoshock::test
