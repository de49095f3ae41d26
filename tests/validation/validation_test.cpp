// The paper's computed conditions (Tables 2-18, listed in scripts/paper_rows.json, which the
// report script docs/validation.md is generated from too), run at the standard preset (the
// paper's resolution) and compared row by row. ctest label `validation`: about 12-13 minutes on
// 2 cores (88 runs). A row outside a tolerance fails; none does now, and the closest margins
// are in docs/validation-notes.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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

// How the rows are run: the paper's stationary-shock quantities in a bulk powder. Cut sides
// (no ordered layer along deposition walls), 20 particles along the shock (the 5-particle bed
// measures the wave within 2-3.3 diameters of the piston, where E_mkin is still 10-15% above
// its stationary value; 11 and 20 particles agree within the seed spread), and 4 packings,
// whose median values and most frequent label are the row's: at the rows on the QDL/D
// threshold one packing decides the label (docs/validation-notes.md).
constexpr int kParticlesAlong = 20;
constexpr int kSeeds = 4;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Ours within a factor of the paper's value either way: the spreads the tolerances come from
// are ratios between the paper's runs of one condition.
void expect_within_factor(double ours, double paper, double factor, const std::string& where) {
  EXPECT_GT(ours, paper / factor) << where;
  EXPECT_LT(ours, paper * factor) << where;
}

class PaperRow : public ::testing::TestWithParam<int> {};

TEST_P(PaperRow, AgreesWithThePaper) {
  const nlohmann::json row = paper_rows().at(GetParam());
  PowderRunConfig c;
  c.material = *find_material(row.at("material").get<std::string>());
  c.porosity = row.at("porosity").get<double>();
  c.sizes = {{row.at("d_min").get<double>() * 1e-6, row.at("d_max").get<double>() * 1e-6, 1.0}};
  c.piston_velocity = row.at("u").get<double>() * 1e3;
  c.particles_along = kParticlesAlong;
  c.bed_sides = BedSides::kCut;
  std::vector<double> rho_f_s, p_st_s, e_int_s, e_mkin_s, width_s;
  std::map<std::string, int> labels;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    c.seed = static_cast<std::uint64_t>(seed);
    const PowderRunResult r = run_powder(c, nullptr, nullptr);
    rho_f_s.push_back(r.rho_final);
    p_st_s.push_back(r.p_st);
    e_int_s.push_back(r.e_int);
    e_mkin_s.push_back(r.e_mkin);
    width_s.push_back(r.shock_width_over_d);
    ++labels[short_regime(r.regime)];
  }
  const std::string where = row.at("table").get<std::string>() + " " +
                            row.at("material").get<std::string>() +
                            " u=" + std::to_string(row.at("u").get<double>());
  // Density: the paper reports a 5-10% spread of densities behind the front; its upper end,
  // 10%, since a row's rho_f is one sample of that spread.
  const double rho_f = row.at("rho_f").get<double>() * 1e3;
  EXPECT_NEAR(median(rho_f_s), rho_f, 0.10 * rho_f) << where;
  // P_st (eq 38) follows from rho_f and u; the paper's P_cal/P_st spread is 7-34%; 15% here.
  const double p_st = row.at("p_st").get<double>() * 1e9;
  EXPECT_NEAR(median(p_st_s), p_st, 0.15 * p_st) << where;
  // Internal energy at pore collapse: a factor of 2 either way, the largest spread the paper
  // reports between its runs of nearly one condition. Tables 13 and 16 at 0.67 km/s give 87.0 and
  // 172.0 kJ/kg for one strength model at porosity 0.19 and 0.18 (nearly one condition: they
  // also differ in size range, and their densities, 8.9 and 8.26 g/cm^3, leave u^2/2 unchanged);
  // Tables 10 and 11, the same bed at 3x the size, differ by up to 1.44x. A ratio, not a +-% band,
  // because the spread is multiplicative (a +-60% band allowed 2.5x low but only 1.6x high).
  const double e_int = row.at("e_int").get<double>() * 1e3;
  expect_within_factor(median(e_int_s), e_int, 2.0, where);
  // Peak microkinetic energy: Tables 10 and 11 differ by up to 1.7x; a factor of 2.5 here.
  const double e_mkin = row.at("e_mkin").get<double>() * 1e3;
  expect_within_factor(median(e_mkin_s), e_mkin, 2.5, where);
  // Front thickness, Table 18's 0.1-0.9 Delta/d, where the paper gives it: a factor of 2.5
  // either way, as E_mkin's and for the same reason. Table 18's runs of one condition (small
  // and large particles, short and long beds) differ by up to 1.67x (2.5 against 1.5 at
  // 0.6 GPa), and like E_mkin it is read on one fluctuating profile. Ours is the narrower:
  // 0.42-0.64x the paper's at porosity 0.4 from 6.9 GPa (docs/validation-notes.md).
  if (row.contains("width") && !row.at("width").is_null())
    expect_within_factor(median(width_s), row.at("width").get<double>(), 2.5, where);
  // The label: the most frequent over the packings; a tie is no match. Closest to a tolerance:
  // Table 13 at 0.67 km/s, E_int 1.94x the paper's 87.0, whose own E_int + E_mkin is 0.59 of
  // u^2/2 where ours is 0.98 (docs/validation-notes.md).
  std::string top;
  int top_count = 0, at_top = 0;
  for (const auto& [label, count] : labels) {
    if (count > top_count) {
      top = label;
      top_count = count;
      at_top = 1;
    } else if (count == top_count) {
      ++at_top;
    }
  }
  EXPECT_EQ(at_top, 1) << where << ": two labels tied";
  EXPECT_EQ(top, row.at("regime").get<std::string>()) << where;
}

INSTANTIATE_TEST_SUITE_P(Tables2to18, PaperRow, ::testing::Range(0, 22));

}  // namespace
}  // namespace mesoshock
