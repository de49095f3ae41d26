// Every scene of tests/scenes run through `mesoshock run --scene`, with its mass and energy
// balance: closed tubes, pistons, inflow through transmitting sides (the planar Noh problem
// along either axis), flow leaving through every side (a disk carried across the mesh).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../common/client_run.hpp"

namespace {

std::vector<std::string> scene_files() {
  std::vector<std::string> files;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(MESOSHOCK_SOURCE_DIR) + "/tests/scenes"))
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  return files;
}

TEST(SceneBalance, EveryScenesBalanceIsRoundOff) {
  const std::vector<std::string> files = scene_files();
  ASSERT_GE(files.size(), 8u);
  for (const std::string& f : files) {
    const mesoshock::test::Output o =
        mesoshock::test::run("run --scene " + f + " --output json --no-record");
    ASSERT_EQ(o.status, 0) << f << "\n" << o.out;
    const auto end = o.out.find_last_not_of('\n');
    const auto start = o.out.rfind('\n', end);
    const auto j = nlohmann::json::parse(o.out.substr(start == std::string::npos ? 0 : start + 1));
    // The balance is exact in exact arithmetic: every work and flux through a side is counted
    // (the Lagrange step's work on the edge nodes, the internal energy advected through the
    // edge faces, the kinetic energy of the dual fluxes and of the piston's prescribed nodes).
    // What remains is the round-off of sums over 1e3-1e5 cells and 1e2-1e4 steps: 1e-15 to
    // 2e-13 measured. 1e-11 leaves a factor of 50 over the largest; a boundary term left out
    // shows as 1e-6 to 1e8 (the inflow scenes measured 2e-6 and 3e8 before it was counted).
    EXPECT_LT(j.at("stats").at("mass_error").get<double>(), 1e-11) << f;
    EXPECT_LT(j.at("stats").at("energy_error").get<double>(), 1e-11) << f;
  }
}

}  // namespace
