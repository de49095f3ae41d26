#pragma once
// The revision of what a run computes. The same spec run at two revisions may give different
// numbers, or numbers that mean different things, so stored results are compared and reused
// only within one revision: the server answers a spec from its stored result only if that
// result was computed at the running revision, and every result (CLI JSON, JobResult, the
// `results_revision` column of the job database, the HDF5 root attribute) carries it, so a
// campaign table can be filtered to results that are comparable.
//
// Bump it with every change that alters a reported number or its definition, and say why here:
//   1  results computed before the revision was recorded (stored rows show NULL).
//   2  the macrokinetic energy of eq (36) from the plain mean of u_y across the row's powder
//      (each cell by its area, the piston's dense layer left out), as the seed paper prints
//      it (was the mass-weighted mean); E_mkin and the regime label move.
//   3  packing: disks that would reach less than a quarter radius into the bed (slivers at its
//      clipped top) are dropped and S found again, so the beds of some seeds change and their
//      results move; new JobSpec option bed_sides (walls, the default and the only kind before,
//      or cut from a wider deposition).
//   4  strength: the deviator of eq (16) is advanced with the end-of-step velocity (the
//      staggered leapfrog), so elastic modes no longer grow; every result of a material with
//      strength moves (slab waves, powder E_mkin, E_int, P_cal, rho_f; fluids are unchanged).
//      Powder beds run at one reference size and scaled back, so results no longer depend on
//      the particle size (they move by round-off, and by a frame where the count used to round
//      up); monodisperse beds deposit without overlaps; the remap shares an emptied donor
//      between its two faces. New results: slab us_elastic_km_s, us_plastic_km_s,
//      plateau_noise; e_int_per_mass_kj_kg beside e_int_kj_kg; predict and the campaign's
//      Nesterenko columns on the Mie-Grueneisen-consistent porous Hugoniot.
//   5  profiles: a row's means are over the bed's part of the row (the piston's dense layer's
//      area left out of the denominator as its mass already was), so piston material carried
//      into the bed no longer dilutes the density, pressure, energies and porosity there; rows
//      without piston material are unchanged to the bit. rho_f, P_cal, E_int and E_mkin move
//      where the measuring window holds piston material (most at the highest velocities:
//      porosity 0.7 at 5 km/s, rho_f 4.54 -> 5.94 g/cc, P_cal 84 -> 106 GPa). New result:
//      the classifier's ratio e_mkin_over_e_ds. The regime is spelled quasistatic,
//      transitional or dynamic in every output (the values are those of revision 4).
//   6  the time step: general scenes without strength (gases, fluids) take separate sound
//      (0.7) and flow (0.5) limits instead of 0.5 of the summed one (timestep_control.hpp), so
//      their results move (clover_bm_short's kinetic energy 1.1906 -> 1.1918 J/m in 106 steps
//      instead of 188); powder beds, slabs and scenes with strength are unchanged to the bit.
namespace mesoshock {

inline constexpr int kResultsRevision = 6;

}  // namespace mesoshock
