// The contract between a material's EOS and the Steinberg-Guinan strength model: the model
// reads the melt energy of eq (22) and the temperature of eq (25) from the EOS it is given (the
// material slot's own), through Eos::melt_state and its batch form Eos::melt_states.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mesoshock/eos.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/strength.hpp"
#include "solver/solver.hpp"

namespace mesoshock {
namespace {

MaterialParams get(const std::string& name) {
  return *find_material(name);
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

// States of every kind the strength update meets: inside the isentrope tables (eta in
// (0.5, 3)), below and above them, void, cold and hot, up to beyond the melt energy.
std::vector<std::pair<double, double>> states(const MaterialParams& m) {
  std::vector<std::pair<double, double>> s;
  for (const double eta : {0.0, 0.3, 0.5, 0.97, 1.0, 1.13, 1.6, 2.9, 3.0, 3.4})
    for (const double e : {-2e4, 0.0, 1e5, 6e5, 2e6}) s.push_back({eta * m.rho0, e});
  return s;
}

// The model's G and Y are those of eqs (19)-(20) with E_m and T of the EOS passed to it, to the
// bit: the expressions below are evaluate()'s, operation for operation (the softening factor
// by the same polynomial where |x| < 2^-7, std::exp elsewhere), with the melt state read from
// the EOS's own melt_state. Bit equality is the claim: the model has no other source of E_m
// and T than the EOS it is given.
TEST(StrengthEosContract, ModelReadsTheEosMeltStateToTheBit) {
  for (const char* name : {"ni-alloy-1", "stainless-steel", "ni-alloy-1-heavy"}) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    const SteinbergGuinan sg(m, eos);
    int solid = 0;
    for (const auto& [rho, e] : states(m)) {
      if (!(rho > 0)) continue;
      const double p = eos.pressure(rho, e), eps = 0.0;
      const MeltState s = eos.melt_state(rho, e);
      // The contract's melt state is the EOS's melt_and_temperature.
      const MeltState direct = eos.melt_and_temperature(rho, e);
      ASSERT_TRUE(same_bits(s.melt_energy_volumetric, direct.melt_energy_volumetric)) << name;
      ASSERT_TRUE(same_bits(s.temperature, direct.temperature)) << name;
      ASSERT_TRUE(same_bits(s.eta_inv_cbrt, direct.eta_inv_cbrt)) << name;
      const StrengthState got = sg.evaluate(rho, e, p, eps);
      const double E = m.rho0 * e;
      if (E >= s.melt_energy_volumetric) {  // molten, eq (22)
        EXPECT_EQ(got.shear_modulus, 0.0) << name << " rho " << rho << " e " << e;
        continue;
      }
      ++solid;
      const double x = -m.f * std::max(E, 0.0) / (s.melt_energy_volumetric - E);
      const double soft = detail::exp_softening(x);
      const double thermal = m.b * (s.temperature - m.t_ref);
      const double p_scaled = p * s.eta_inv_cbrt;
      const double hard = std::min(m.y0 * std::pow(1.0 + m.beta * (m.eps_i + 0.0), m.n), m.y_max);
      const double g = std::max(0.0, m.g0 * (1.0 + m.a_g * p_scaled - thermal) * soft);
      const double y = std::max(0.0, hard * (1.0 + m.a_y * p_scaled - thermal) * soft);
      EXPECT_TRUE(same_bits(got.shear_modulus, g)) << name << " rho " << rho << " e " << e;
      EXPECT_TRUE(same_bits(got.yield, y)) << name << " rho " << rho << " e " << e;
    }
    EXPECT_GT(solid, 20) << name;  // most of the grid is solid: the check is not vacuous
  }
}

// The batch form that the strength update calls once per row equals melt_state per state to
// the bit, for a sub-range starting inside the row (as the update passes [lo, hi)), with states
// inside, below and above the tables and void.
TEST(StrengthEosContract, BatchMeltStatesEqualTheScalarOnes) {
  for (const char* name : {"ni-alloy-1", "stainless-steel"}) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    std::vector<double> rho, e;
    for (const auto& [r, en] : states(m)) {
      rho.push_back(r);
      e.push_back(en);
    }
    const std::size_t n = rho.size(), lo = 3;
    std::vector<double> rows(3 * n, -7.0);
    const MeltStateArrays out{rows.data(), rows.data() + n, rows.data() + 2 * n};
    eos.melt_states(n - lo, rho.data() + lo, e.data() + lo, out.from(lo));
    for (std::size_t i = 0; i < lo; ++i) EXPECT_EQ(rows[i], -7.0) << "wrote before lo";
    for (std::size_t i = lo; i < n; ++i) {
      if (!(rho[i] > 0)) continue;  // void: the model does not read it
      const MeltState s = eos.melt_state(rho[i], e[i]);
      EXPECT_TRUE(same_bits(out.melt_energy_volumetric[i], s.melt_energy_volumetric)) << i;
      EXPECT_TRUE(same_bits(out.temperature[i], s.temperature)) << i;
      EXPECT_TRUE(same_bits(out.eta_inv_cbrt[i], s.eta_inv_cbrt)) << i;
    }
  }
}

// An EOS that is not Mie-Grueneisen but has a melt curve carries strength through the
// contract alone: a stiffened linear EOS with a constant heat capacity and a melt energy
// rising linearly with compression (made up for the test, not a physical model).
class LinearMeltEos final : public Eos {
 public:
  explicit LinearMeltEos(const MaterialParams& m) : m_(m) {}
  void pressure_soundspeed(std::size_t n, const double* rho, const double* e, double* p,
                           double* cs) const override {
    for (std::size_t i = 0; i < n; ++i) {
      p[i] = m_.rho0 * m_.c0 * m_.c0 * (rho[i] / m_.rho0 - 1.0) + 2.0 * rho[i] * e[i];
      cs[i] = m_.c0;
    }
  }
  double temperature(double, double e) const override {
    return m_.t_ref + m_.rho0 * e / m_.cp_volumetric;
  }
  bool has_melt() const override { return true; }
  MeltState melt_state(double rho, double e) const override {
    const double eta = rho / m_.rho0;
    return {melt_energy(eta), temperature(rho, e), 1.0 / std::cbrt(eta)};
  }
  // E_m = c_p (T_m0 - T_ref) eta^2, per unit initial volume (Pa).
  double melt_energy(double eta) const {
    return m_.cp_volumetric * (m_.t_m0 - m_.t_ref) * eta * eta;
  }

 private:
  MaterialParams m_;
};

TEST(StrengthEosContract, AnotherEosWithAMeltCurveCarriesStrength) {
  const auto m = get("ni-alloy-1");
  const LinearMeltEos eos(m);
  const MieGruneisenEos mg(m);
  const SteinbergGuinan sg(m, eos), sg_mg(m, mg);
  // A warm compressed state: G from eqs (19)-(20) with this EOS's T and E_m, computed here from
  // their formulas; 1e-12 relative: a few roundings and exp against its polynomial (1e-16).
  const double rho = 1.1 * m.rho0, e = 1e5, p = 5e9;
  const double E = m.rho0 * e, t = m.t_ref + E / m.cp_volumetric;
  const double em = m.cp_volumetric * (m.t_m0 - m.t_ref) * 1.1 * 1.1;
  const double want =
      m.g0 * (1 + m.a_g * p / std::cbrt(1.1) - m.b * (t - m.t_ref)) * std::exp(-m.f * E / (em - E));
  const StrengthState got = sg.evaluate(rho, e, p, 0.0);
  EXPECT_NEAR(got.shear_modulus, want, 1e-12 * want);
  // The model used this EOS, not the material's Mie-Grueneisen one (which sg_mg holds): the two
  // temperatures differ by tens of kelvin here, so G differs by more than 1e-4 relative.
  EXPECT_GT(std::abs(sg_mg.evaluate(rho, e, p, 0.0).shear_modulus - got.shear_modulus),
            1e-4 * want);
  // Above this EOS's melt energy G and Y vanish (eq 22).
  const double e_molten = 1.01 * eos.melt_energy(1.0) / m.rho0;
  EXPECT_EQ(sg.evaluate(m.rho0, e_molten, 0.0, 0.0).shear_modulus, 0.0);
  EXPECT_EQ(sg.evaluate(m.rho0, e_molten, 0.0, 0.0).yield, 0.0);

  // The row form with the contract's default batch (melt_state per state) gives evaluate()'s
  // bits.
  std::vector<double> r, en, pr, eps;
  std::vector<std::uint8_t> wanted;
  for (int i = 1; i <= 30; ++i)
    for (const double strain : {0.0, 0.01, 0.5, 2.0}) {
      r.push_back(m.rho0 * (0.8 + 0.02 * i));
      en.push_back(-5e4 + 8e4 * i);  // beyond the melt energy from eta = 1.2 on
      pr.push_back(1e8 * (i - 5));
      eps.push_back(strain);
      wanted.push_back(1);
    }
  const std::size_t n = r.size();
  std::vector<double> shear(n), yield(n), rows(3 * n);
  sg.evaluate_range(0, n, wanted.data(), r.data(), en.data(), pr.data(), eps.data(), shear.data(),
                    yield.data(), {rows.data(), rows.data() + n, rows.data() + 2 * n});
  int molten = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const StrengthState s = sg.evaluate(r[i], en[i], pr[i], eps[i]);
    EXPECT_TRUE(same_bits(s.shear_modulus, shear[i])) << i;
    EXPECT_TRUE(same_bits(s.yield, yield[i])) << i;
    molten += s.shear_modulus == 0;
  }
  EXPECT_GT(molten, 0);  // the grid reaches the melt
}

// The ideal gas has no melt curve, so it cannot carry strength: its EOS says so, and a gas with
// a yield strength is rejected with the field and the reason, at every entry (JSON, the
// parameter check, the EOS factory) before a run starts.
TEST(StrengthEosContract, IdealGasWithStrengthIsRejectedNamingTheField) {
  const auto gas = ideal_gas(1.4, "argon");
  const auto eos = make_eos(gas);
  EXPECT_FALSE(eos->has_melt());
  EXPECT_TRUE(MieGruneisenEos(get("ni-alloy-1")).has_melt());
  EXPECT_THROW(eos->melt_state(1.0, 1.0), std::logic_error);

  auto expect_field_error = [](auto&& f) {
    try {
      f();
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("material.y0_gpa must be 0 for eos ideal-gas"), std::string::npos)
          << what;
      EXPECT_NE(what.find("'argon'"), std::string::npos) << what;
      EXPECT_NE(what.find("melt"), std::string::npos) << what;
    }
  };
  auto strong = gas;
  strong.y0 = 1e9;
  expect_field_error([&] { validate_material(strong); });
  expect_field_error([&] { make_eos(strong); });
  expect_field_error([&] { SteinbergGuinan{strong, *eos}; });
  expect_field_error([&] {
    material_from_json(
        nlohmann::json{{"name", "argon"}, {"eos", "ideal-gas"}, {"gamma", 1.4}, {"y0_gpa", 0.5}});
  });
  // A gas without strength is accepted and the model gives it none.
  EXPECT_EQ(SteinbergGuinan(gas, *eos).evaluate(1.0, 2.5, 1.0, 0.0).yield, 0.0);
}

// A material slot with strength builds one set of isentrope tables (its EOS's, which the
// strength model reads), not two: a solver with a strength slot (ni-alloy-1) and a fluid slot
// (ni-alloy-1-fluid) builds exactly two. The count is exact (a construction counter), not a
// timing or a memory reading.
TEST(StrengthEosContract, OneIsentropePerSlot) {
  solver::Grid g;
  g.nx = g.ny = 4;
  g.dx = g.dy = 1e-5;
  std::vector<solver::Solver::SlotInit> slots(2);
  slots[0].params = get("ni-alloy-1");
  slots[1].params = get("ni-alloy-1-fluid");
  for (auto& s : slots) s.vf.assign(16, 0.5f);
  const std::vector<float> u(16, 0.0f), v(16, 0.0f);
  const std::size_t before = MieGruneisenEos::isentrope_tables_built();
  const solver::Solver solver(g, std::move(slots), u, v, Boundary::kSymmetry, Boundary::kSymmetry,
                              Boundary::kSymmetry, Boundary::kSymmetry, 0.0, 0.0,
                              TimestepControl::summed(0.5));
  EXPECT_EQ(MieGruneisenEos::isentrope_tables_built() - before, 2u);
  ASSERT_TRUE(solver.slots()[0].has_strength());
  EXPECT_FALSE(solver.slots()[1].has_strength());
  // The model holds its slot's own EOS (by address): still that object once the slots have been
  // moved into the solver's vector.
  EXPECT_EQ(&solver.slots()[0].strength->eos(), solver.slots()[0].eos.get());
}

// The model keeps the address of its EOS, so a temporary EOS, which would dangle, is refused at
// compile time; a named one is taken.
static_assert(!std::is_constructible_v<SteinbergGuinan, const MaterialParams&, MieGruneisenEos&&>);
static_assert(
    std::is_constructible_v<SteinbergGuinan, const MaterialParams&, const MieGruneisenEos&>);

}  // namespace
}  // namespace mesoshock
