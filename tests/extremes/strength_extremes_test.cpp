// Strength at the low-velocity edge of the envelope (ctest label `extremes`): elastic-plastic
// slabs stay free of noise for five transit times and report the two waves apart, each against
// a reference computed here from the jump conditions; powder beds with strength keep every
// cell above ambient temperature and conserve energy. Built a second time with
// MESOSHOCK_STRENGTH_EXTREMES_LONG, it holds only the 2000-cell slab (label `validation`).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "mesoshock/eos.hpp"
#include "mesoshock/general_scene.hpp"
#include "mesoshock/run.hpp"

namespace mesoshock {
namespace {

const MaterialParams& ni_alloy_1() {
  static const MaterialParams m = *find_material("ni-alloy-1");
  return m;
}

#if !MESOSHOCK_STRENGTH_EXTREMES_LONG
// ---------------------------------------------------------------------------------------------
// The reference: the two-wave structure of a slab in uniaxial strain, from the Rankine-Hugoniot
// jump conditions with the material's Mie-Grueneisen EOS. Strain eps = 1 - rho0 / rho,
// longitudinal stress sigma = p + s_yy (compression positive); in uniaxial strain the von Mises
// stress is |s_yy - s_xx| and s_yy = 2/3 of it.

struct ElasticLimit {
  double eps = 0, sigma = 0, e = 0;  // strain, stress (Pa), specific energy (J/kg)
  double u = 0, us = 0;              // particle velocity and wave speed, m/s
};

// Shear modulus and yield of eqs (19)-(20) with their pressure hardening (A, A' over
// eta^(1/3)), without the thermal term (the elastic wave heats the solid by under 1 K) and, when
// `hardened` is false, with G0 and Y0 alone: elastic-perfectly-plastic.
double shear_modulus(const MaterialParams& m, double p, double eta, bool hardened) {
  return hardened ? m.g0 * (1 + m.a_g * p / std::cbrt(eta)) : m.g0;
}
double yield_stress(const MaterialParams& m, double p, double eta, bool hardened) {
  return hardened ? m.y0 * (1 + m.a_y * p / std::cbrt(eta)) : m.y0;
}

// The elastic limit along the hypoelastic path of uniaxial strain (eq 16: ds = 2G de'), stepped
// in strain until the von Mises stress reaches the yield; the precursor is the Rayleigh line from
// rest to that state.
ElasticLimit elastic_limit(const MaterialParams& m, bool hardened) {
  const MieGruneisenEos eos(m);
  const double d = 1e-7;
  double eps = 0, e = 0, vm = 0, sigma = 0;
  for (int k = 0; k < 1000000; ++k) {
    const double eta = 1 / (1 - eps - d);
    const double p0 = eos.pressure(m.rho0 / (1 - eps), e);
    const double vm_next = vm + 2 * shear_modulus(m, p0, 1 / (1 - eps), hardened) * d;
    const double p = eos.pressure(m.rho0 * eta, e + sigma * d / m.rho0);
    const double y = yield_stress(m, p, eta, hardened);
    if (vm_next >= y) {
      // The step that crosses the yield, cut where it reaches it (linear in the step).
      const double t = (y - vm) / (vm_next - vm);
      eps += t * d;
      const double pe = eos.pressure(m.rho0 / (1 - eps), e + sigma * t * d / m.rho0);
      ElasticLimit s;
      s.eps = eps;
      s.sigma = pe + 2.0 / 3.0 * yield_stress(m, pe, 1 / (1 - eps), hardened);
      s.e = 0.5 * s.sigma * eps / m.rho0;  // the jump's energy, from rest
      s.us = std::sqrt(s.sigma / (m.rho0 * eps));
      s.u = s.us * eps;
      return s;
    }
    e += sigma * d / m.rho0;
    eps += d;
    vm = vm_next;
    sigma = p + 2.0 / 3.0 * vm;
  }
  return {};
}

// The plastic wave that carries the material from the elastic limit to the piston velocity
// `up` (m/s) in the lab frame, at the yield stress of that limit held constant. The state behind
// it: sigma = p(rho, e) + 2/3 Y with e from the jump's energy balance; the wave speed in the
// material ahead is the Rayleigh line's, its lab speed that plus the precursor's velocity.
double plastic_wave_speed(const MaterialParams& m, const ElasticLimit& el, double up,
                          bool hardened) {
  const MieGruneisenEos eos(m);
  const double y = yield_stress(m, el.sigma - 2.0 / 3.0 * m.y0, 1 / (1 - el.eps), hardened);
  auto wave = [&](double eps2, double& u2) {
    double sigma2 = el.sigma;
    for (int it = 0; it < 50; ++it) {
      const double e2 = el.e + 0.5 * (el.sigma + sigma2) * (eps2 - el.eps) / m.rho0;
      sigma2 = eos.pressure(m.rho0 / (1 - eps2), e2) + 2.0 / 3.0 * y;
    }
    const double u_lagrange = std::sqrt((sigma2 - el.sigma) / (m.rho0 * (eps2 - el.eps)));
    u2 = el.u + u_lagrange * (eps2 - el.eps);
    return el.u + u_lagrange * (1 - el.eps);
  };
  double lo = el.eps * (1 + 1e-9), hi = 0.3, u2 = 0;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    wave(mid, u2);
    (u2 < up ? lo : hi) = mid;
  }
  return wave(0.5 * (lo + hi), u2);
}

TEST(StrengthReference, MatchesTheIndependentFigures) {
  // The reference itself against the published figures for this material: the Hugoniot
  // elastic limit of the pressure-hardened Steinberg-Guinan solid, 1.239 GPa, and the
  // elastic-perfectly-plastic wave at 0.1 km/s, 4.848 km/s. 0.5% each, half the 1% the slab is
  // held to: the reference computes 1.2413 GPa and 4.831 km/s (0.2% and 0.35% off), the
  // difference being what each neglects (here the energy of the elastic path raises the
  // pressure by 0.4%; the yield's pressure hardening behind the plastic wave, left out of a
  // perfectly plastic solid, would add 0.3% to its speed). The closed form
  // (K + 4G0/3) Y0 / (2 G0) = 1.225 GPa is the limit without pressure hardening or the
  // Hugoniot's curvature.
  const MaterialParams& m = ni_alloy_1();
  const ElasticLimit hardened = elastic_limit(m, true);
  EXPECT_NEAR(hardened.sigma, 1.239e9, 5e-3 * 1.239e9);
  const ElasticLimit epp = elastic_limit(m, false);
  const double us = plastic_wave_speed(m, epp, 100.0, false);
  EXPECT_NEAR(us, 4848.0, 5e-3 * 4848.0);
}

#endif

// ---------------------------------------------------------------------------------------------
// Slabs: the pressure's noise over the middle half of the plateau behind the main wave after
// five transit times of the slab (the run lengthens the mesh so the fronts stay inside it).

struct SlabCase {
  std::string name;
  double up = 0;  // m/s
  int cells = 0;
};

void PrintTo(const SlabCase& c, std::ostream* os) {
  *os << c.name;
}

class StrengthSlabNoise : public ::testing::TestWithParam<SlabCase> {};

TEST_P(StrengthSlabNoise, PlateauQuietForFiveTransits) {
  const SlabCase& k = GetParam();
  SlabRunOptions o;
  o.transits = 5;
  const SlabRunResult r = run_slab(ni_alloy_1(), k.up, k.cells, o, nullptr, nullptr);
  // 1% is the requirement. The elastic update is neutrally stable and the viscosity damps the
  // fronts' ringing: below 2e-5 measured (docs/accuracy.md), where the time-centred update of
  // the deviator left 35% at 0.05 km/s on 400 cells.
  EXPECT_LT(r.plateau_noise, 0.01);
  std::printf("%s: plateau noise %.2e, p_cal %.4g GPa\n", k.name.c_str(), r.plateau_noise,
              r.p_cal * 1e-9);
  EXPECT_LT(r.run.stats.energy_error, 1e-3);
  EXPECT_LT(r.run.stats.mass_error, 1e-10);
}

#if MESOSHOCK_STRENGTH_EXTREMES_LONG
// 2000 cells, where the cost (as the square of the cells: 5 transits make 12500 cells and
// 20000 steps, minutes on one core) puts it with the long runs (ctest label `validation`).
INSTANTIATE_TEST_SUITE_P(LowVelocityFine, StrengthSlabNoise,
                         ::testing::Values(SlabCase{"u_0p05_2000", 50.0, 2000}),
                         [](const ::testing::TestParamInfo<SlabCase>& i) { return i.param.name; });
#else
// 400 cells from below the elastic limit to 0.3 km/s; the 2000-cell case is built apart
// (MESOSHOCK_STRENGTH_EXTREMES_LONG, above).
INSTANTIATE_TEST_SUITE_P(LowVelocity, StrengthSlabNoise,
                         ::testing::Values(SlabCase{"below_elastic_limit_0p02_400", 20.0, 400},
                                           SlabCase{"u_0p05_400", 50.0, 400},
                                           SlabCase{"u_0p1_400", 100.0, 400},
                                           SlabCase{"u_0p3_400", 300.0, 400}),
                         [](const ::testing::TestParamInfo<SlabCase>& i) { return i.param.name; });

TEST(StrengthSlab, WaveSpeedsAndElasticLimit) {
  // 0.1 km/s on 2000 cells: the plastic wave (4.85 km/s) trails the precursor (6.0 km/s) by a
  // fifth of its travel, a clear precursor plateau. 1% each is the requirement.
  const MaterialParams& m = ni_alloy_1();
  const SlabRunResult r = run_slab(m, 100.0, 2000, nullptr, nullptr);
  const ElasticLimit hardened = elastic_limit(m, true);
  const ElasticLimit epp = elastic_limit(m, false);
  EXPECT_NEAR(r.hel, hardened.sigma, 0.01 * hardened.sigma);
  EXPECT_NEAR(r.us_elastic, hardened.us, 0.01 * hardened.us);
  const double us_plastic = plastic_wave_speed(m, epp, 100.0, false);
  EXPECT_NEAR(r.us_plastic, us_plastic, 0.01 * us_plastic);
  // us is the main shock, the plastic one.
  EXPECT_EQ(r.us, r.us_plastic);
}

TEST(StrengthSlab, BelowTheElasticLimitOneElasticWave) {
  // 0.02 km/s is below the elastic limit's particle velocity (25 m/s): one elastic wave at
  // the longitudinal sound speed (the elastic reference's chord speed, 1%), no plastic wave
  // and no precursor amplitude to report.
  const MaterialParams& m = ni_alloy_1();
  const SlabRunResult r = run_slab(m, 20.0, 2000, nullptr, nullptr);
  const ElasticLimit hardened = elastic_limit(m, true);
  EXPECT_NEAR(r.us_elastic, hardened.us, 0.01 * hardened.us);
  EXPECT_EQ(r.us_plastic, 0.0);
  EXPECT_EQ(r.hel, 0.0);
  EXPECT_EQ(r.us, r.us_elastic);
}

// ---------------------------------------------------------------------------------------------
// Powder with strength at low velocity: beds of 10 x 5 particles at the fast preset.

struct PowderCase {
  std::string name;
  std::string material;
  double porosity = 0;
  double up = 0;        // m/s
  double end_time = 0;  // s; 0: until the front has crossed the bed
};

void PrintTo(const PowderCase& c, std::ostream* os) {
  *os << c.name;
}

// The specific energy, internal plus microkinetic (J/kg), of the compacted powder behind the
// front, averaged over the frames in which the front is between 30% and 80% of the bed: the
// rows from 20% to 60% of the way from the piston face to the front, their energy over their
// mass. The front is the highest row whose mean particle velocity has reached u/2 (the powder
// ahead is at rest). Frames is set to -1 if no frame qualifies.
double energy_behind_front(const PowderRunResult& r, double up, int& frames) {
  double sum = 0;
  frames = 0;
  const double height = r.bed_top - r.bed_bottom;
  for (const ProfileFrame& f : r.frames) {
    const double y_piston = r.bed_bottom + up * f.time_s;
    double y_front = 0;
    for (std::size_t k = f.y_m.size(); k-- > 0;)
      if (f.velocity_m_s[k] >= 0.5 * up) {
        y_front = f.y_m[k];
        break;
      }
    if (y_front < r.bed_bottom + 0.3 * height || y_front > r.bed_bottom + 0.8 * height) continue;
    const double len = y_front - y_piston;
    double energy = 0, mass = 0;
    for (std::size_t k = 0; k < f.y_m.size(); ++k)
      if (f.y_m[k] > y_piston + 0.2 * len && f.y_m[k] < y_piston + 0.6 * len) {
        energy += f.e_int[k] + f.e_mkin[k];
        mass += f.density_kg_m3[k];
      }
    if (mass <= 0) continue;
    sum += energy / mass;
    ++frames;
  }
  if (frames == 0) {
    frames = -1;
    return 0;
  }
  return sum / frames;
}

class StrengthPowder : public ::testing::TestWithParam<PowderCase> {};

TEST_P(StrengthPowder, NoCellBelowAmbientAndEnergyConserved) {
  const PowderCase& k = GetParam();
  PowderRunConfig c;
  c.material = *find_material(k.material);
  c.porosity = k.porosity;
  c.sizes = {{0.74e-6, 0.88e-6, 1.0}};
  c.piston_velocity = k.up;
  c.fidelity = Fidelity::kFast;
  c.particles_across = 10;
  c.particles_along = 5;
  c.end_time = k.end_time;
  const PowderRunResult r = run_powder(c, nullptr, nullptr);
  const auto& f = r.final_fields;
  auto field = [&](const std::string& name) -> const std::vector<float>& {
    const auto it = std::find(f.names.begin(), f.names.end(), name);
    EXPECT_NE(it, f.names.end()) << name;
    return f.values[static_cast<std::size_t>(it - f.names.begin())];
  };
  const auto& density = field("density");
  const auto& energy = field("internal_energy");
  const auto& void_fraction = field("void_fraction");
  // The temperature of eq (25) of every cell holding more than 1% solid, at the solid's own
  // density (the cell's mass over its solid volume). The floor is 290 K: the bed starts at
  // 300 K, and the only cooling the model has is the elastic expansion of unloading solid
  // (thermoelastic, about 0.6 K per 0.1% of volumetric strain); plastic work only heats.
  const MieGruneisenEos eos(c.material);
  double t_min = 1e30;
  for (std::size_t i = 0; i < density.size(); ++i) {
    const double solid = 1.0 - void_fraction[i];
    if (solid <= 0.01 || density[i] <= 0) continue;
    t_min = std::min(t_min, eos.temperature(density[i] / solid, energy[i]));
  }
  EXPECT_GE(t_min, 290.0);
  EXPECT_GE(r.e_int, 0.0);
  EXPECT_GE(r.e_int_behind, 0.0);
  std::printf("%s: T_min %.1f K, E_int %.4g kJ/kg, E_int behind %.4g kJ/kg\n", k.name.c_str(),
              t_min, r.e_int * 1e-3, r.e_int_behind * 1e-3);
  // Energy behind the front: a steady front from a piston at u leaves u^2/2 per unit mass as
  // internal energy (heat, the particles' microkinetic and elastic energy) besides the bulk
  // motion's u^2/2, so E_int + E_mkin -> u^2/2. At these velocities the front is not steady
  // (the particle velocity falls from u at the piston towards the front as the skeleton
  // loads), so the ratio is held to the paper's own spread: its Tables 13 and 16, nearly one
  // condition, differ by a factor of 2 in E_int (87.0 and 172.0 kJ/kg at 0.67 km/s) and its
  // Table 13 puts E_int + E_mkin at 0.59 of u^2/2; held to 0.5-2. A negative internal energy
  // (the failure this guards against) gives a ratio below zero.
  const double half_u2 = 0.5 * k.up * k.up;
  int frames = 0;
  const double sum = energy_behind_front(r, k.up, frames);
  EXPECT_GT(frames, 0);
  EXPECT_GT(sum, 0.5 * half_u2);
  EXPECT_LT(sum, 2.0 * half_u2);
  std::printf("%s: (E_int + E_mkin) behind the front / (u^2/2) = %.3f over %d frames\n",
              k.name.c_str(), sum / half_u2, frames);
  // The extremes suite's bounds: mass to 1e-10, energy to 1e-3 of the work done.
  EXPECT_LT(r.stats.mass_error, 1e-10);
  EXPECT_LT(r.stats.energy_error, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    LowVelocity, StrengthPowder,
    // At porosity 0.7 and 0.02 km/s the front needs about 0.15 us to cross the bed; 0.1 us
    // takes it past 60% of the bed, where the frames behind it are measured, at two thirds of
    // the cost.
    ::testing::Values(PowderCase{"porosity_0p4_0p05", "ni-alloy-1", 0.4, 50.0},
                      PowderCase{"porosity_0p7_0p02", "ni-alloy-1", 0.7, 20.0, 1e-7},
                      PowderCase{"heavy_porosity_0p7_0p02", "ni-alloy-1-heavy", 0.7, 20.0, 1e-7}),
    [](const ::testing::TestParamInfo<PowderCase>& i) { return i.param.name; });

#endif  // MESOSHOCK_STRENGTH_EXTREMES_LONG

}  // namespace
}  // namespace mesoshock
