#include "solver/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace mesoshock::solver {
namespace {

struct CellKinematics {
  double u, v, spin;
};

CellKinematics kinematics(const Solver& s, int i, int j) {
  const auto& g = s.grid();
  const auto& u = s.nodes().u;
  const auto& v = s.nodes().v;
  CellKinematics k{};
  s.cell_velocity(i, j, k.u, k.v);
  const double dvdx =
      (v[g.n(i + 1, j)] + v[g.n(i + 1, j + 1)] - v[g.n(i, j)] - v[g.n(i, j + 1)]) / (2 * g.dx);
  const double dudy =
      (u[g.n(i, j + 1)] + u[g.n(i + 1, j + 1)] - u[g.n(i, j)] - u[g.n(i + 1, j)]) / (2 * g.dy);
  k.spin = 0.5 * (dvdx - dudy);  // eq (37)
  return k;
}

}  // namespace

ProfileFrame compute_profiles(const Solver& s) {
  const auto& g = s.grid();
  const double vcell = g.cell_volume();
  ProfileFrame f;
  f.time_s = s.time();
  const auto ny = static_cast<std::size_t>(g.ny);
  for (auto* q : {&f.y_m, &f.e_tkin, &f.e_int, &f.e_mkin, &f.e_macro, &f.pressure_pa,
                  &f.density_kg_m3, &f.spin_1_s, &f.porosity, &f.velocity_m_s, &f.stress_yy_pa})
    q->assign(ny, 0.0);
  for (int j = 0; j < g.ny; ++j) {
    double mass = 0, mom = 0, v_area = 0, area = 0, ke = 0, ie = 0, p = 0, syy = 0, spin = 0,
           voidf = 0, excluded_row = 0;
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = g.c(i, j);
      double m_cell = 0, vs = 0, excluded = 0;
      for (const auto& sl : s.slots()) {
        const double vol = sl.vol[c];
        if (vol <= 0) continue;
        if (!sl.diagnostic) {
          excluded += vol;
          continue;
        }
        m_cell += sl.rho[c] * vol;
        ie += sl.rho[c] * vol * sl.e[c];  // eq (33) per element: rho_i e_i V_i
        p += sl.p[c] * vol;               // eq (34)
        syy += (sl.p[c] - (sl.has_strength() ? sl.syy[c] : 0.0)) * vol;
        vs += vol;
      }
      const CellKinematics k = kinematics(s, i, j);
      mass += m_cell;
      mom += m_cell * k.v;
      // The cell's share of the row's powder area: all of it but a non-diagnostic slot's
      // (the piston's dense layer), whose cells are not part of the bed being measured.
      const double w = std::max(0.0, 1.0 - excluded / vcell);
      excluded_row += std::min(excluded, vcell);
      v_area += w * k.v;
      area += w;
      ke += 0.5 * m_cell * (k.u * k.u + k.v * k.v);  // eq (32)
      if (vs > 0) spin += std::abs(k.spin) * vs;
      voidf += s.cells().void_vol[c];
    }
    // The row's bed volume: the row less the piston's dense layer (a non-diagnostic slot), so
    // that piston material carried into the bed (jets into the pores at the highest velocities
    // and porosities: up to 30% of a row at porosity 0.7 and 5 km/s) does not dilute the bed's
    // means. A row with no piston material keeps the plain row volume, to the bit; a row of
    // piston material alone reads zero.
    const double row_vol = vcell * g.nx - excluded_row;
    const std::size_t jj = static_cast<std::size_t>(j);
    f.y_m[jj] = g.y_centre(j);
    if (!(row_vol > 1e-9 * vcell * g.nx)) continue;
    f.density_kg_m3[jj] = mass / row_vol;
    f.pressure_pa[jj] = p / row_vol;
    f.stress_yy_pa[jj] = syy / row_vol;
    f.e_tkin[jj] = ke / row_vol;
    f.e_int[jj] = ie / row_vol;
    // Eq (36): E_Mkin = rho u^2 / 2 with rho the row's mean density (34) and u the plain mean
    // of u_y over the row's width, (1/l) int u_y dx, every cell counted by its area (the
    // printed dy is a typo for dx). Void carries no momentum and its nodes rest at u = 0 (the
    // momentum remap sets them so), so in a row with open pores this mean lies below the row's
    // momentum over its mass. Only the shock-direction component enters, as printed; the
    // symmetry planes keep the mean of u_x near zero. With this mean E_mkin can come out
    // negative where fast, light cells sit beside slow, dense ones (in compacted rows by up to
    // a few per cent of E_tkin); it is floored at zero.
    const double u_across = area > 0 ? v_area / area : 0.0;
    f.e_macro[jj] = 0.5 * (mass / row_vol) * u_across * u_across;
    f.e_mkin[jj] = std::max(0.0, f.e_tkin[jj] - f.e_macro[jj]);
    // The mean particle velocity of the profiles (and of the front width) is the row's
    // momentum over its mass: the velocity of its material, not of its area.
    f.velocity_m_s[jj] = mass > 0 ? mom / mass : 0.0;
    f.spin_1_s[jj] = spin / row_vol;
    f.porosity[jj] = voidf / row_vol;
  }
  return f;
}

FieldSnapshot snapshot(const Solver& s) {
  const auto& g = s.grid();
  const double vcell = g.cell_volume();
  FieldSnapshot snap;
  snap.time_s = s.time();
  snap.nx = g.nx;
  snap.ny = g.ny;
  snap.dx = g.dx;
  snap.dy = g.dy;
  snap.names = {"density",    "pressure", "internal_energy", "velocity_x",
                "velocity_y", "material", "void_fraction",   "plastic_strain"};
  const std::size_t n_common = snap.names.size();
  for (std::size_t m = 0; m < s.slots().size(); ++m)
    snap.names.push_back("volume_fraction_" + std::to_string(m + 1));
  snap.values.assign(snap.names.size(), std::vector<float>(static_cast<std::size_t>(g.nx) * g.ny));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = g.c(i, j);
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      double mass = 0, p = 0, ie = 0, eps = 0, best = 0;
      int dominant = 0;
      for (std::size_t m = 0; m < s.slots().size(); ++m) {
        const auto& sl = s.slots()[m];
        const double vol = sl.vol[c];
        if (vol <= 0) continue;
        mass += sl.rho[c] * vol;
        p += sl.p[c] * vol;
        ie += sl.rho[c] * vol * sl.e[c];
        if (sl.has_strength()) eps += sl.eps[c] * vol;
        snap.values[n_common + m][k] = static_cast<float>(vol / vcell);
        if (vol > best) {
          best = vol;
          dominant = static_cast<int>(m) + 1;
        }
      }
      if (s.cells().void_vol[c] > best) dominant = 0;
      double u, v;
      s.cell_velocity(i, j, u, v);
      snap.values[0][k] = static_cast<float>(mass / vcell);
      snap.values[1][k] = static_cast<float>(p / vcell);
      snap.values[2][k] = static_cast<float>(mass > 0 ? ie / mass : 0.0);
      snap.values[3][k] = static_cast<float>(u);
      snap.values[4][k] = static_cast<float>(v);
      snap.values[5][k] = static_cast<float>(dominant);
      snap.values[6][k] = static_cast<float>(s.cells().void_vol[c] / vcell);
      snap.values[7][k] = static_cast<float>(eps / vcell);
    }
  return snap;
}

FieldSummary summarise(const Solver& s) {
  const auto& g = s.grid();
  const Balance b = s.balance();
  FieldSummary f;
  f.volume = g.cell_volume() * g.nx * g.ny;
  f.mass = b.mass;
  f.internal_energy = b.internal;
  f.kinetic_energy = b.kinetic;
  f.total_energy = b.internal + b.kinetic;
  f.density = b.mass / f.volume;
  double p = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = g.c(i, j);
      for (const auto& sl : s.slots())
        if (sl.vol[c] > 0) p += sl.p[c] * sl.vol[c];
    }
  f.pressure = p / f.volume;
  return f;
}

void balance_errors(const Solver& s, double& mass_error, double& energy_error) {
  const Balance b0 = s.initial_balance();
  const Balance b = s.balance();
  const double e0 = b0.internal + b0.kinetic, e = b.internal + b.kinetic;
  mass_error =
      std::abs(b.mass - b0.mass - b.mass_in) / std::max(b0.mass + std::abs(b.mass_in), 1e-300);
  // Energy error relative to the larger of the energy that crossed the boundaries (gross:
  // work, advected internal and kinetic energy, removed slivers) and the initial energy. A
  // driven bed starting at rest is measured against the work done on it, an inflow against
  // what flowed in, a closed problem against what it holds.
  const double scale = std::max(b.energy_exchanged, std::abs(e0));
  energy_error = std::abs(e - e0 - b.energy_in) / std::max(scale, 1e-300);
}

}  // namespace mesoshock::solver
