#pragma once
// A real one-host Slurm cluster for the tests: munged with its own key, socket and pid file,
// slurmctld and slurmd in the foreground (so their pids are the children this fixture forked),
// a slurm.conf with one node `localhost` of this machine's CPUs, one partition, SlurmUser=root,
// every state, spool and log file in a temporary directory and its own ports. SLURM_CONF points
// the Slurm commands (and the servers the tests start) at it. Stopping sends SIGTERM to exactly
// the processes started here, SIGKILL after a few seconds.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "temp_dir.hpp"

namespace mesoshock::test {

// Output of a shell command (stdout), and its exit status.
struct ShellResult {
  int code = -1;
  std::string out;
};
inline ShellResult shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline bool on_path(const std::string& program) {
  return shell("command -v " + program + " >/dev/null").code == 0;
}

class SlurmCluster {
 public:
  // Ports of this cluster (in the range given to the Slurm tests).
  static constexpr int kSlurmctldPort = 51210;
  static constexpr int kSlurmdPort = 51211;

  // Why a cluster cannot be started here (empty when it can): Slurm needs root for
  // SlurmUser=root and slurmd, and the packages slurm-wlm and munge.
  static std::string unavailable() {
    if (geteuid() != 0) return "the Slurm tests start slurmd and need root";
    for (const char* p : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol"}) {
      if (!on_path(p)) return std::string(p) + " is not installed (deploy/bootstrap.sh)";
    }
    return "";
  }

  SlurmCluster() {
    // munged refuses a socket directory that others cannot traverse.
    chmod(dir_.path().c_str(), 0755);
    for (const char* d : {"state", "spool", "log", "munge"}) {
      std::filesystem::create_directories(dir_.file(d));
    }
    chmod(dir_.file("munge").c_str(), 0755);
    write_key();
    write_conf();
    setenv("SLURM_CONF", conf().c_str(), 1);
    munged_ = spawn(
        {"munged", "--foreground", "--socket=" + socket(),
         "--pid-file=" + dir_.file("munge/munged.pid"), "--key-file=" + key(),
         "--log-file=" + dir_.file("log/munged.log"), "--seed-file=" + dir_.file("munge/seed")},
        dir_.file("log/munged.out"));
    wait_until([&] { return std::filesystem::exists(socket()); }, "munged's socket");
    slurmctld_ = spawn({"slurmctld", "-D", "-i", "-f", conf()}, dir_.file("log/slurmctld.out"));
    start_slurmd();
  }

  ~SlurmCluster() {
    // Batch jobs first (their slurmstepd processes belong to this cluster), then the daemons.
    if (slurmctld_ > 0) {
      shell("scancel --me --full >/dev/null 2>&1");
      wait_until([&] { return shell("squeue -h --me -t R,CG").out.empty(); }, "", 10);
    }
    stop(slurmd_);
    stop(slurmctld_);
    stop(munged_);
  }

  SlurmCluster(const SlurmCluster&) = delete;
  SlurmCluster& operator=(const SlurmCluster&) = delete;

  void start_slurmd() {
    slurmd_ = spawn({"slurmd", "-D", "-N", "localhost", "-f", conf()}, dir_.file("log/slurmd.out"));
    wait_until([&] { return shell("sinfo -h -n localhost -o %T").out.rfind("idle", 0) == 0; },
               "the node to be idle", 60);
  }
  void stop_slurmd() {
    stop(slurmd_);
    slurmd_ = -1;
  }
  // The controller stopped and started again from its saved state (the jobs it had).
  void stop_slurmctld() {
    stop(slurmctld_);
    slurmctld_ = -1;
  }
  void start_slurmctld() {
    slurmctld_ = spawn({"slurmctld", "-D", "-f", conf()}, dir_.file("log/slurmctld.out"));
    wait_until([&] { return shell("sinfo -h -o %T").code == 0; }, "slurmctld to answer", 60);
  }

  std::string conf() const { return dir_.file("slurm.conf"); }
  std::string log_dir() const { return dir_.file("log"); }
  int cpus() const { return cpus_; }

 private:
  std::string socket() const { return dir_.file("munge/munge.socket"); }
  std::string key() const { return dir_.file("munge.key"); }

  void write_key() {
    std::random_device rd;
    std::string bytes(1024, '\0');
    for (auto& c : bytes) c = static_cast<char>(rd());
    std::ofstream(key(), std::ios::binary) << bytes;
    chmod(key().c_str(), 0600);
  }

  void write_conf() {
    cpus_ = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::ofstream c(conf());
    c << "ClusterName=mesoshock-test\n"
      << "SlurmctldHost=localhost(127.0.0.1)\n"
      << "SlurmUser=root\n"
      << "SlurmctldPort=" << kSlurmctldPort << "\n"
      << "SlurmdPort=" << kSlurmdPort << "\n"
      << "AuthType=auth/munge\nCredType=cred/munge\n"
      << "AuthInfo=socket=" << socket() << "\n"
      << "StateSaveLocation=" << dir_.file("state") << "\n"
      << "SlurmdSpoolDir=" << dir_.file("spool") << "\n"
      << "SlurmctldPidFile=" << dir_.file("slurmctld.pid") << "\n"
      << "SlurmdPidFile=" << dir_.file("slurmd.pid") << "\n"
      << "SlurmctldLogFile=" << dir_.file("log/slurmctld.log") << "\n"
      << "SlurmdLogFile=" << dir_.file("log/slurmd.log")
      << "\n"
      // No cgroups in a test container: processes tracked by parentage, no task binding.
      << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
      << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
      << "SchedulerType=sched/builtin\nSelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
      << "MpiDefault=none\nSwitchType=switch/none\n"
      // A node that was down is usable again as soon as its slurmd registers.
      << "ReturnToService=2\nSlurmdTimeout=30\n"
      // Ended jobs stay listed by squeue for the whole test (the count of batch jobs per job).
      << "MinJobAge=900\n"
      << "NodeName=localhost NodeAddr=127.0.0.1 CPUs=" << cpus_
      << " RealMemory=4000 State=UNKNOWN\n"
      << "PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n";
  }

  pid_t spawn(const std::vector<std::string>& argv, const std::string& out) {
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      FILE* f = std::freopen(out.c_str(), "a", stdout);
      (void)f;
      dup2(STDOUT_FILENO, STDERR_FILENO);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    return pid;
  }

  static void stop(pid_t pid) {
    if (pid <= 0) return;
    ::kill(pid, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      if (waitpid(pid, nullptr, WNOHANG) == pid) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }

  template <class Pred>
  void wait_until(Pred ok, const std::string& what, int seconds = 30) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      if (ok()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!what.empty()) {
      throw std::runtime_error("Slurm test cluster: timed out waiting for " + what + " (logs in " +
                               log_dir() + ")");
    }
  }

  TempDir dir_;
  int cpus_ = 1;
  pid_t munged_ = -1, slurmctld_ = -1, slurmd_ = -1;
};

}  // namespace mesoshock::test
