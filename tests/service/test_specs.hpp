#pragma once
// Job specs and a client launcher shared by the service tests.
#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "mesoshock/v1/mesoshock.pb.h"
#include "server_process.hpp"

namespace mesoshock::test {

// The smallest powder bed: 2 x 1 particles at 4 cells per diameter (well under a second). In
// the flat form, the form clients send (job_kind.hpp).
inline v1::JobSpec tiny_powder(std::uint64_t seed = 1) {
  v1::JobSpec s;
  s.mutable_material()->set_name("ni-alloy-1");
  s.set_porosity(0.4);
  auto* d = s.add_sizes();
  d->set_d_min_um(0.74);
  d->set_d_max_um(0.88);
  s.set_velocity_km_s(0.75);
  s.set_particles_across(2);
  s.set_particles_along(1);
  s.set_cells_per_diameter(4);
  s.set_seed(seed);
  return s;
}

struct CliRun {
  int code;
  std::string out;
};

// Runs the client with args; stdout captured, stderr appended to `err` (a file).
inline CliRun cli(const std::string& args, const std::string& err) {
  const std::string cmd = kClientBinary + " " + args + " 2>>" + err;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace mesoshock::test
