#pragma once
// The engine's entry points for a whole run: a plain configuration in, an observer for progress
// and profile frames, a cancel token checked every step, a result out. No gRPC, protobuf or
// SQLite here: the server and the CLI convert their messages to these structs once.
#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesoshock/field_snapshot.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/scene.hpp"
#include "mesoshock/spec_limits.hpp"
#include "mesoshock/theory.hpp"
#include "mesoshock/timestep_control.hpp"

namespace mesoshock {

class CancelToken {
 public:
  void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

struct Progress {
  double fraction = 0;  // 0..1 of the end condition
  double time_s = 0;
  std::int64_t steps = 0;
  double cell_updates = 0;
  double cell_updates_per_s = 0;
  double eta_s = 0;
};

// Profiles along the shock direction, averaged across it (eq 31), at one time. Energies are per
// unit volume of the mesh (J/m^3), as eqs (32)-(36) define them per element.
struct ProfileFrame {
  double time_s = 0;
  std::vector<double> y_m;
  std::vector<double> e_tkin, e_int, e_mkin, e_macro;  // J/m^3, eqs (32), (33), (36)
  std::vector<double> pressure_pa, density_kg_m3;      // eq (34)
  std::vector<double> spin_1_s;                        // eq (37), mean |omega|
  std::vector<double> porosity, velocity_m_s;          // void fraction, mean u_y
  std::vector<double> stress_yy_pa;  // longitudinal stress p - s_yy (compression positive)
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_progress(const Progress&) {}
  virtual void on_frame(const ProfileFrame&) {}
};

enum class Fidelity { kFast, kStandard, kFine };

// Cells per mean particle diameter of a preset (engine/src/run/fidelity.hpp has the table and
// why: docs/presets.md and docs/accuracy.md measure what each costs and gives).
double fidelity_cells_per_diameter(Fidelity f);

struct PowderRunConfig {
  MaterialParams material;
  // Defaults and limits: spec_limits.hpp.
  double porosity = limits::kPorosity.default_value;
  std::vector<SizeInterval> sizes;  // m
  double piston_velocity = 0;       // m/s
  int particles_across = static_cast<int>(limits::kParticlesAcross.default_value);
  int particles_along = static_cast<int>(limits::kParticlesAlong.default_value);
  double cells_per_diameter = 0;  // 0: from the fidelity preset
  Fidelity fidelity = Fidelity::kStandard;
  std::uint64_t seed = 1;
  BedSides bed_sides = BedSides::kWalls;  // the bed's sides: deposition walls or cut (scene.hpp)
  double end_time = 0;                    // s; 0: until the shock has crossed the bed (automatic)
  int frames = 0;                         // profile frames over the run; 0: from the preset
  // Field snapshots of the run's time series, the last the end state: up to this many, evenly
  // spaced in time on the profile frames; 0 or 1: the end state only.
  int snapshots = 0;
  int threads = static_cast<int>(limits::kThreads.default_value);
  bool skip_quiet = true;  // skip rows no wave has reached (results unchanged, less work)
  // The bed's time-step control; not a spec field: studies of the step set it
  // (bench/timestep_study.cpp).
  TimestepControl timestep = TimestepControl::summed(kSummedSafety);
};

struct RunStats {
  double wall_s = 0;
  std::int64_t steps = 0;
  std::int64_t cells = 0;   // cells in the mesh
  double cell_updates = 0;  // cells advanced, summed over steps
  double cell_updates_per_s = 0;
  double cells_advanced_fraction = 0;  // cell_updates / (cells * steps)
  double mass_error = 0;               // relative, after boundary fluxes
  // Relative to the energy that crossed the boundaries, or to the initial energy if larger.
  double energy_error = 0;
  int material_slots = 0;
  double removed_mass_fraction = 0;  // slivers the remap removed, relative to the mesh mass
};

struct FieldSummary {
  double volume = 0, mass = 0;       // m^3 per m depth, kg per m depth
  double density = 0, pressure = 0;  // means (kg/m^3, Pa)
  double internal_energy = 0, kinetic_energy = 0, total_energy = 0;  // J per m depth
};

struct PowderRunResult {
  bool cancelled = false;
  Regime regime = Regime::kQuasistatic;
  double rho_final = 0;        // kg/m^3
  double p_st = 0, p_cal = 0;  // Pa
  // J/kg of fully dense material: per unit volume over the initial solid density rho_s, the
  // paper's measure in Tables 2-17 (for E_int: at complete pore collapse, where the compacted
  // material is at rho >= rho_s, so it is rho/rho_s times the specific energy there).
  double e_int = 0, e_mkin = 0;
  double e_int_per_mass = 0;  // J/kg, the specific internal energy at complete pore collapse
  double e_d = 0;             // geometrically necessary energy, J/kg
  // What the classifier reads: E_mkin / E_ds(Y0, achieved porosity) (classifier_ratio); NaN for
  // a material without strength.
  double e_mkin_over_e_ds = 0;
  // How sure the label is (theory.hpp, regime_margin): ln(ratio / nearest threshold), that
  // threshold, and whether the margin is inside the packings' spread; NaN, NaN, false without
  // strength (every such run is dynamic whatever its energy).
  double regime_margin = 0, regime_threshold = 0;
  bool near_threshold = false;
  double e_int_behind = 0;     // J/kg, specific internal energy of the compacted layer
  double e_mkin_collapse = 0;  // J/kg of dense material, at the row of complete pore collapse
  std::vector<double> e_mkin_frame_peaks;  // J/kg of dense material, each counted frame's peak
  double shock_width_over_d = 0;
  double achieved_porosity = 0;
  double us = 0;  // measured compaction-front speed, m/s
  RunStats stats;
  FieldSummary field_summary;
  std::vector<ProfileFrame> frames;
  FieldSnapshot final_fields;  // cell fields at the end (for HDF5 and the particle map)
  // The time series asked for (PowderRunConfig::snapshots) before the end: final_fields
  // follows them. Empty when no series was asked for.
  std::vector<FieldSnapshot> snapshots;
  double mean_diameter = 0;  // m, of the packed particles
  // Mesh cells per mean particle diameter as built (d_mean / dx): E_mkin and so the regime label
  // depend on it (docs/validation-notes.md, "The mesh in the validation's beds").
  double cells_per_diameter = 0;
  double rho_solid = 0;                // kg/m^3, of the particle material
  double bed_bottom = 0, bed_top = 0;  // m, the bed's extent along y in the mesh
};

}  // namespace mesoshock

namespace mesoshock {

// Checks every field against the supported envelope; throws std::invalid_argument whose message
// names the field and its allowed range. Called before anything is queued or run.
void validate_powder_config(const PowderRunConfig& c);

// Runs one powder scene: packing, rasterisation, solver, diagnostics, regime label.
// observer and cancel may be null. A cancelled run returns with result.cancelled = true.
PowderRunResult run_powder(const PowderRunConfig& c, RunObserver* observer,
                           const CancelToken* cancel);

// The result as the protobuf JSON mapping with snake_case keys: regime, rho_final_g_cc,
// p_st_gpa, p_cal_gpa, e_int_kj_kg (over rho_s, the tables' measure), e_int_per_mass_kj_kg (the
// specific internal energy), e_mkin_kj_kg, e_d_kj_kg, shock_width_over_d,
// achieved_porosity, us_km_s, stats{...}, field_summary{...}; beside them the local run's
// diagnostics e_int_behind_kj_kg, e_mkin_collapse_kj_kg, e_mkin_frames_kj_kg{...} and
// cells_per_diameter (the mesh as built).
nlohmann::json result_to_json(const PowderRunResult& r);
// The plain word for the run's regime margin ("near the threshold", "clear of the threshold"),
// the JSON's regime_certainty.
std::string regime_certainty_of(const PowderRunResult& r);
nlohmann::json stats_to_json(const RunStats& s);
nlohmann::json field_summary_to_json(const FieldSummary& f);

}  // namespace mesoshock
