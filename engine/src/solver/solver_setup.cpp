// Solver construction, equation-of-state update, boundary conditions and balances.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "solver/solver.hpp"

namespace mesoshock::solver {

Solver::Solver(const Grid& grid, std::vector<SlotInit> slots, const std::vector<float>& vx,
               const std::vector<float>& vy, Boundary left, Boundary right, Boundary bottom,
               Boundary top, double piston_velocity, double ramp_time, TimestepControl timestep)
    : grid_(grid),
      left_(left),
      right_(right),
      bottom_(bottom),
      top_(top),
      halo_(grid, left, right, bottom, top),
      piston_velocity_(piston_velocity),
      ramp_time_(ramp_time),
      timestep_(timestep) {
  const std::size_t nc = grid_.cell_count(), nn = grid_.node_count();
  const double vcell = grid_.cell_volume();
  for (auto& init : slots) {
    MaterialSlot s;
    s.params = init.params;
    s.eos = make_eos(init.params);
    // The model holds the address of the EOS object, which the unique_ptr keeps in place when
    // the slot is moved into slots_.
    if (init.params.has_strength()) s.strength.emplace(init.params, *s.eos);
    s.diagnostic = init.diagnostic;
    s.vol.assign(nc, 0.0);
    s.rho.assign(nc, 0.0);
    s.e.assign(nc, 0.0);
    s.p.assign(nc, 0.0);
    for (auto* f : {&s.f_vol, &s.f_mass, &s.f_energy}) f->assign(nc, 0.0);
    if (s.has_strength()) {
      for (auto* f : {&s.sxx, &s.syy, &s.sxy, &s.szz, &s.eps, &s.f_sxx, &s.f_syy, &s.f_sxy,
                      &s.f_szz, &s.f_eps})
        f->assign(nc, 0.0);
    }
    for (int j = 0; j < grid_.ny; ++j) {
      for (int i = 0; i < grid_.nx; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * grid_.nx + i;
        const std::size_t c = grid_.c(i, j);
        const double f = std::clamp(static_cast<double>(init.vf[k]), 0.0, 1.0);
        s.vol[c] = f * vcell;
        const double rho = init.density.empty() ? 0.0 : init.density[k];
        s.rho[c] = rho > 0 ? rho : init.params.rho0;
        s.e[c] = init.energy.empty() ? 0.0 : init.energy[k];
      }
    }
    slots_.push_back(std::move(s));
  }
  auto& cf = cells_;
  for (auto* f : {&cf.mass, &cf.pressure, &cf.p_force, &cf.q, &cf.cs, &cf.sxx, &cf.syy, &cf.sxy,
                  &cf.shear_speed2, &cf.vol_lag, &cf.vfx, &cf.vfy, &cf.mfx, &cf.mfy, &cf.void_vol,
                  &cf.f_void, &cf.mass_post})
    f->assign(nc, 0.0);
  cf.open.assign(nc, 0);
  cf.pure_slot.assign(nc, -1);
  cf.flux_slots.assign(nc, 0);
  if (slots_.size() > static_cast<std::size_t>(CellFields::kAloneFlag))
    throw std::invalid_argument("solver: at most 64 material slots");
  auto& nf = nodes_;
  for (auto* f : {&nf.u, &nf.v, &nf.ke_loss_specific, &nf.u_new, &nf.v_new}) f->assign(nn, 0.0);
  for (auto& f : nf.shared) f.assign(nn, 0.0);
  // Initial nodal velocity: mean of the adjacent interior cells' velocities.
  for (int j = 0; j <= grid_.ny; ++j) {
    for (int i = 0; i <= grid_.nx; ++i) {
      double su = 0, sv = 0;
      int cnt = 0;
      for (int dj = -1; dj <= 0; ++dj)
        for (int di = -1; di <= 0; ++di) {
          const int ci = i + di, cj = j + dj;
          if (ci < 0 || cj < 0 || ci >= grid_.nx || cj >= grid_.ny) continue;
          const std::size_t k = static_cast<std::size_t>(cj) * grid_.nx + ci;
          su += vx.empty() ? 0.0 : vx[k];
          sv += vy.empty() ? 0.0 : vy[k];
          ++cnt;
        }
      nodes_.u[grid_.n(i, j)] = cnt ? su / cnt : 0.0;
      nodes_.v[grid_.n(i, j)] = cnt ? sv / cnt : 0.0;
    }
  }
  active_rows_ = grid_.ny;
  apply_cell_boundaries();
  apply_node_boundaries(nodes_.u, nodes_.v);
  update_eos();
  top_p0_ = 0;
  if (top_ == Boundary::kTransmitting) {
    top_p0_ = cells_.pressure[grid_.c(0, grid_.ny - 1)];
    top_v0_ = nodes_.v[grid_.n(0, grid_.ny)];
  }
  update_active_rows_initial();
  initial_ = balance();
}

double Solver::piston_velocity_now() const {
  // Eq (14): u(t) = u min(1, (t/t_blend)^2).
  if (ramp_time_ <= 0) return piston_velocity_;
  const double s = time_ / ramp_time_;
  return piston_velocity_ * std::min(1.0, s * s);
}

// The volume the cell may lose in the coming step, estimated from its velocity divergence at
// the start of the step and the largest step the controller allows (1.1 x the last one), with
// a factor 2 of margin for a compression that is still speeding up. Nodes beyond the mesh edge
// are clamped onto it (ghost cells only feed the deviator loading of the wall nodes).
double Solver::closing_volume(int i, int j) const {
  const auto& g = grid_;
  if (dt_allowed_ <= 0) return 0;
  auto node = [&](int a, int b) { return g.n(std::clamp(a, 0, g.nx), std::clamp(b, 0, g.ny)); };
  const auto& u = nodes_.u;
  const auto& v = nodes_.v;
  const double du = u[node(i + 1, j)] + u[node(i + 1, j + 1)] - u[node(i, j)] - u[node(i, j + 1)];
  const double dv = v[node(i, j + 1)] + v[node(i + 1, j + 1)] - v[node(i, j)] - v[node(i + 1, j)];
  const double rate = 0.5 * (du * g.dy + dv * g.dx);  // d(volume)/dt, m^2/s per unit depth
  return rate < 0 ? -rate * 2.0 * 1.1 * dt_allowed_ : 0.0;
}

void Solver::update_eos() {
  // A single-material scene takes a body compiled for one slot (as sweep_slots; a fast path,
  // see set_fast_paths).
  if (slots_.size() == 1 && fast_paths_)
    update_eos_slots<1>();
  else
    update_eos_slots<0>();
}

template <std::size_t kSlots>
void Solver::update_eos_slots() {
  const auto& g = grid_;
  const double vcell = g.cell_volume();
  const double inv_vcell = 1.0 / vcell;  // volume averages by multiplication
  const int j_end = std::min(g.ny + Grid::kGhost, active_rows_ + Grid::kGhost);
  // The EOS is evaluated only where a material is present: batched over each row, one
  // dispatch per material and row, on the cells of the row that hold it (gathered when the row
  // is not full of it; in a powder bed a cell holds about one of its 3-5 slots). Each row's
  // mixture state follows at once; the materials' sound speeds are kept for that row only
  // (the mixture keeps their maximum), which saves a mesh array per material.
  const std::size_t stride = static_cast<std::size_t>(g.cell_stride());
  const std::size_t nslot = kSlots > 0 ? kSlots : slots_.size();
  auto& cf = cells_;
  const bool strength = any_strength();
#pragma omp parallel num_threads(threads_)
  {
    std::vector<std::size_t> idx(stride);
    std::vector<double> rho(stride), e(stride), p(stride), cs(stride);
    std::vector<double> cs_row(nslot * stride);  // [slot][cell of the row]
    const RowBalance::Share share(row_balance_, -Grid::kGhost, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      const std::size_t c0 = g.c(-Grid::kGhost, j);
      for (std::size_t m = 0; m < nslot; ++m) {
        auto& s = slots_[m];
        double* s_cs = &cs_row[m * stride];
        std::size_t n = 0;
        for (std::size_t k = c0; k < c0 + stride; ++k) {
          if (s.vol[k] > 0) {
            idx[n++] = k;
          } else {
            s.p[k] = 0;
            s_cs[k - c0] = 0;
          }
        }
        if (n == stride) {
          s.eos->pressure_soundspeed(n, &s.rho[c0], &s.e[c0], &s.p[c0], s_cs);
        } else if (n > 0) {
          for (std::size_t q = 0; q < n; ++q) rho[q] = s.rho[idx[q]], e[q] = s.e[idx[q]];
          s.eos->pressure_soundspeed(n, rho.data(), e.data(), p.data(), cs.data());
          for (std::size_t q = 0; q < n; ++q) s.p[idx[q]] = p[q], s_cs[idx[q] - c0] = cs[q];
        }
      }
      if (kSlots == 1 && !strength) {
        mix_one_fluid_row(j, cs_row.data());
        continue;
      }
      for (int i = -Grid::kGhost; i < g.nx + Grid::kGhost; ++i) {
        const std::size_t c = g.c(i, j);
        const std::size_t k = c - c0;
        double mass = 0, p_mix = 0, cs_max = 0, sxx = 0, syy = 0, sxy = 0, shear2 = 0, vs = 0;
        for (std::size_t m = 0; m < nslot; ++m) {
          const auto& s = slots_[m];
          const double vol = s.vol[c];
          if (vol <= 0) continue;
          vs += vol;
          mass += s.rho[c] * vol;
          p_mix += s.p[c] * vol;
          cs_max = std::max(cs_max, cs_row[m * stride + k]);
          if (s.has_strength()) {
            sxx += s.sxx[c] * vol;
            syy += s.syy[c] * vol;
            sxy += s.sxy[c] * vol;
            const double g0 = s.params.g0;
            shear2 = std::max(shear2, 4.0 * g0 / (3.0 * std::max(s.rho[c], 1e-30)));
          }
        }
        // Eq (34): volume-fraction weighted pressure; void contributes nothing.
        cf.mass[c] = mass;
        cf.pressure[c] = p_mix * inv_vcell;
        cf.void_vol[c] = std::max(0.0, vcell - vs);
        // A cell that still holds open pore space is stress-free on its nodes (see
        // kOpenPoreFraction): its stress deviator does not load the mesh. One the coming step
        // will close counts as solid already.
        const bool open = cf.void_vol[c] > kOpenPoreFraction * vcell &&
                          cf.void_vol[c] - kOpenPoreFraction * vcell > closing_volume(i, j);
        cf.open[c] = open;
        cf.cs[c] = open ? 0.0 : cs_max;
        // Without a material with strength these four are zero, as the constructor left them:
        // not storing them again saves a quarter of this loop's memory traffic.
        if (strength) {
          cf.sxx[c] = open ? 0.0 : sxx * inv_vcell;
          cf.syy[c] = open ? 0.0 : syy * inv_vcell;
          cf.sxy[c] = open ? 0.0 : sxy * inv_vcell;
          cf.shear_speed2[c] = open ? 0.0 : shear2;
        }
      }
    }
  }
}

// The mixture state of row j where one slot without strength is the only material: the
// general loop of update_eos_slots with its one-slot sums written as selects, so that it
// vectorises; the open-pore test, which reads the nodes, runs after it on the cells with
// void. (The stress deviators and shear speeds stay zero, as in the general loop.)
void Solver::mix_one_fluid_row(int j, const double* cs_row) {
  const auto& g = grid_;
  const double vcell = g.cell_volume();
  const double inv_vcell = 1.0 / vcell;
  const auto& s = slots_[0];
  auto& cf = cells_;
  const std::size_t c0 = g.c(-Grid::kGhost, j);
  const int n = g.cell_stride();
  const double* __restrict vol = &s.vol[c0];
  const double* __restrict rho = &s.rho[c0];
  const double* __restrict p = &s.p[c0];
  double* __restrict mass = &cf.mass[c0];
  double* __restrict pressure = &cf.pressure[c0];
  double* __restrict void_vol = &cf.void_vol[c0];
  double* __restrict cs = &cf.cs[c0];
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const bool here = vol[k] > 0;
    // 0 + x as the general loop's sums form it (it turns a -0 into +0).
    const double vs = here ? 0.0 + vol[k] : 0.0;
    mass[k] = here ? 0.0 + rho[k] * vol[k] : 0.0;
    pressure[k] = (here ? 0.0 + p[k] * vol[k] : 0.0) * inv_vcell;
    void_vol[k] = std::max(0.0, vcell - vs);
    cs[k] = here ? std::max(0.0, cs_row[k]) : 0.0;
  }
  for (int k = 0; k < n; ++k) {
    const std::size_t c = c0 + static_cast<std::size_t>(k);
    const int i = k - Grid::kGhost;
    const bool open = cf.void_vol[c] > kOpenPoreFraction * vcell &&
                      cf.void_vol[c] - kOpenPoreFraction * vcell > closing_volume(i, j);
    cf.open[c] = open;
    if (open) cf.cs[c] = 0.0;
  }
}

// Ghost cells: mirror images at symmetry planes (shear flips sign so the wall carries no shear
// traction, eq 15), zero-gradient copies at transmitting and driven (inflow) boundaries.
void Solver::apply_cell_boundaries() {
  std::vector<HaloField> fields;
  for (auto& s : slots_) {
    for (auto* f : {&s.vol, &s.rho, &s.e, &s.p}) fields.push_back({f, Centring::kCell});
    if (s.has_strength()) {
      for (auto* f : {&s.sxx, &s.syy, &s.szz, &s.eps}) fields.push_back({f, Centring::kCell});
      fields.push_back({&s.sxy, Centring::kCell, Parity::kOdd, Parity::kOdd});
    }
  }
  const int rows = std::min(active_rows_, grid_.ny);
  halo_.exchange(fields, {rows, rows == grid_.ny});
}

// Ghost nodes: the normal component is odd at a symmetry plane (zero on it, eq 15), the
// tangential one even; a piston holds its nodes at its velocity.
void Solver::apply_node_boundaries(std::vector<double>& u, std::vector<double>& v) const {
  const int rows = std::min(active_rows_, grid_.ny);
  halo_.exchange({{&u, Centring::kNode, Parity::kOdd, Parity::kEven},
                  {&v, Centring::kNode, Parity::kEven, Parity::kOdd}},
                 {rows, rows == grid_.ny});
  halo_.hold_piston(u, v, piston_velocity_now());
}

void Solver::release_scratch() {
  auto drop = [](std::vector<double>& v) { std::vector<double>().swap(v); };
  for (auto& s : slots_)
    for (auto* f :
         {&s.f_vol, &s.f_mass, &s.f_energy, &s.f_sxx, &s.f_syy, &s.f_sxy, &s.f_szz, &s.f_eps})
      drop(*f);
  auto& cf = cells_;
  for (auto* f :
       {&cf.p_force, &cf.vol_lag, &cf.vfx, &cf.vfy, &cf.mfx, &cf.mfy, &cf.f_void, &cf.mass_post})
    drop(*f);
  std::vector<signed char>().swap(cf.pure_slot);
  std::vector<std::uint16_t>().swap(cf.flux_slots);
  auto& nf = nodes_;
  for (auto* f : {&nf.ke_loss_specific, &nf.u_new, &nf.v_new}) drop(*f);
  for (auto& f : nf.shared) drop(f);
  scratch_released_ = true;
}

MESOSHOCK_HOT_LOOPS void Solver::check_state() const {
  const auto& g = grid_;
  auto fail = [&](const char* what, int i, int j, double value) {
    throw std::runtime_error(std::string("solver state became invalid (") + what + " " +
                             std::to_string(value) + ") at cell (" + std::to_string(i) + ", " +
                             std::to_string(j) + ") in step " + std::to_string(steps_));
  };
  // Rows no wave has reached are not updated (active_rows_): after the first step, which
  // checks every row, they hold a state already checked, so only the advanced rows can go bad.
  const int j_end = steps_ <= 1 ? g.ny : std::min(g.ny, active_rows_);
  // Where the first bad value is, and what it is: read only for a row that failed the test.
  auto find_failure = [&](int j) {
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = g.c(i, j);
      for (const auto& s : slots_) {
        if (!std::isfinite(s.vol[c]) || s.vol[c] < 0) fail("volume", i, j, s.vol[c]);
        if (s.vol[c] == 0) continue;
        if (!std::isfinite(s.rho[c]) || s.rho[c] <= 0) fail("density", i, j, s.rho[c]);
        if (!std::isfinite(s.e[c])) fail("energy", i, j, s.e[c]);
      }
      const std::size_t n = g.n(i, j);
      if (!std::isfinite(nodes_.u[n]) || !std::isfinite(nodes_.v[n]))
        fail("velocity", i, j, nodes_.u[n]);
    }
  };
  // The test itself, a row at a time without branches (it runs after every step): a finite
  // value x has x - x == 0; an infinity or a NaN gives NaN.
  auto finite = [](double x) { return x - x == 0; };
  for (int j = 0; j < j_end; ++j) {
    const std::size_t c0 = g.c(0, j), n0 = g.n(0, j);
    int bad = 0;
    for (const auto& s : slots_) {
      const double* vol = &s.vol[c0];
      const double* rho = &s.rho[c0];
      const double* e = &s.e[c0];
#pragma omp simd reduction(+ : bad)
      for (int i = 0; i < g.nx; ++i) {
        const bool vol_ok = finite(vol[i]) & (vol[i] >= 0);
        const bool state_ok = (vol[i] == 0) | (finite(rho[i]) & (rho[i] > 0) & finite(e[i]));
        bad += (vol_ok & state_ok) ? 0 : 1;
      }
    }
    const double* u = &nodes_.u[n0];
    const double* v = &nodes_.v[n0];
#pragma omp simd reduction(+ : bad)
    for (int i = 0; i < g.nx; ++i) bad += (finite(u[i]) & finite(v[i])) ? 0 : 1;
    const bool ok = bad == 0;
    if (!ok) find_failure(j);
  }
}

double Solver::cell_mass(std::size_t c) const {
  double m = 0;
  for (const auto& s : slots_) m += s.rho[c] * s.vol[c];
  return m;
}

Balance Solver::balance() const {
  const auto& g = grid_;
  Balance b;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t c = g.c(i, j);
      for (const auto& s : slots_) {
        const double m = s.rho[c] * s.vol[c];
        b.mass += m;
        b.internal += m * s.e[c];
      }
    }
  // Kinetic energy on the nodes, each carrying a quarter of its interior cells' mass.
  for (int j = 0; j <= g.ny; ++j)
    for (int i = 0; i <= g.nx; ++i) {
      double m = 0;
      for (int dj = -1; dj <= 0; ++dj)
        for (int di = -1; di <= 0; ++di) {
          const int ci = i + di, cj = j + dj;
          if (ci < 0 || cj < 0 || ci >= g.nx || cj >= g.ny) continue;
          m += 0.25 * cell_mass(g.c(ci, cj));
        }
      const std::size_t n = g.n(i, j);
      b.kinetic += 0.5 * m * (nodes_.u[n] * nodes_.u[n] + nodes_.v[n] * nodes_.v[n]);
    }
  b.mass_in = mass_in_;
  b.energy_in = energy_in_;
  b.energy_exchanged = energy_exchanged_;
  return b;
}

}  // namespace mesoshock::solver
