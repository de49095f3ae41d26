// The paper's computed conditions (Tables 2-18, listed in scripts/paper_rows.json, which the
// report script docs/validation.md is generated from too), run at the standard preset (the
// paper's resolution) and compared row by row. ctest label `validation`: about 6 minutes on
// 2 cores. Rows that disagree beyond the paper's spread fail, and are listed as known
// differences in docs/validation.md and the README.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "mesoshock/run.hpp"

namespace mesoshock {
namespace {

nlohmann::json paper_rows() {
  std::ifstream in(std::string(MESOSHOCK_SOURCE_DIR) + "/scripts/paper_rows.json");
  return nlohmann::json::parse(in).at("rows");
}

std::string short_regime(Regime r) {
  switch (r) {
    case Regime::kQuasistatic:
      return "QS";
    case Regime::kQuasistaticDynamicLocally:
      return "QDL";
    default:
      return "D";
  }
}

class PaperRow : public ::testing::TestWithParam<int> {};

TEST_P(PaperRow, AgreesWithThePaper) {
  const nlohmann::json row = paper_rows().at(GetParam());
  PowderRunConfig c;
  c.material = *find_material(row.at("material").get<std::string>());
  c.porosity = row.at("porosity").get<double>();
  c.sizes = {{row.at("d_min").get<double>() * 1e-6, row.at("d_max").get<double>() * 1e-6, 1.0}};
  c.piston_velocity = row.at("u").get<double>() * 1e3;
  c.particles_along = row.at("along").get<int>();
  const PowderRunResult r = run_powder(c, nullptr, nullptr);
  const std::string where = row.at("table").get<std::string>() + " " +
                            row.at("material").get<std::string>() +
                            " u=" + std::to_string(row.at("u").get<double>());
  // Density: the paper reports a 5-10% spread of densities behind the front; its upper end,
  // 10%, since a row's rho_f is one sample of that spread.
  const double rho_f = row.at("rho_f").get<double>() * 1e3;
  EXPECT_NEAR(r.rho_final, rho_f, 0.10 * rho_f) << where;
  // P_st (eq 38) follows from rho_f and u; the paper's P_cal/P_st spread is 7-34%; 15% here.
  const double p_st = row.at("p_st").get<double>() * 1e9;
  EXPECT_NEAR(r.p_st, p_st, 0.15 * p_st) << where;
  // Internal energy at pore collapse: the paper's own values for scenes that should scale
  // alike (Tables 10 and 11, the same bed at 3x the size) differ by up to 44%; 60% here.
  const double e_int = row.at("e_int").get<double>() * 1e3;
  EXPECT_NEAR(r.e_int, e_int, 0.6 * e_int) << where;
  // Peak microkinetic energy: Tables 10 and 11 differ by up to 1.7x; a factor of 2.5 here.
  const double e_mkin = row.at("e_mkin").get<double>() * 1e3;
  EXPECT_GT(r.e_mkin, e_mkin / 2.5) << where;
  EXPECT_LT(r.e_mkin, e_mkin * 2.5) << where;
  // The label. Known difference: the three "quasistatic, dynamic locally" rows at porosity
  // 0.18-0.19 and 0.48 km/s come out dynamic here (our E_mkin is 1.6-2.5x the paper's at that
  // porosity; beds with cut sides bring one of them to QDL at this mesh, but not at fine); see
  // docs/validation.md and docs/validation-notes.md. The rows run between walls, the default.
  EXPECT_EQ(short_regime(r.regime), row.at("regime").get<std::string>()) << where;
}

INSTANTIATE_TEST_SUITE_P(Tables2to18, PaperRow, ::testing::Range(0, 22));

}  // namespace
}  // namespace mesoshock
