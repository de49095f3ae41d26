// The remap keeps, per face, a mask of the slots that cross it and reads a slot's flux arrays
// only where its bit is set; slots from CellFields::kMaskedSlots on have no bit and are always
// written and read (a general scene may have up to 32 materials). Which slot a material sits in
// must not change its result: the same two-gas scene placed in masked slots, beyond the mask,
// or across it gives the same fields bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "mesoshock/general_scene.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {

constexpr int kN = 40;
constexpr std::size_t kSlots = 18;

// A disk of a light gas (gamma 5/3, rho 1, p 1.67) in a denser one (gamma 1.4, rho 0.125,
// p 0.1), in slots a and b of an 18-slot solver whose other slots stay empty. The disk moves
// against the surrounding gas, so faces carry one material, the other, or both.
Solver two_gases_in_slots(std::size_t a, std::size_t b) {
  Grid g;
  g.nx = g.ny = kN;
  g.dx = g.dy = 1.0 / kN;
  std::vector<Solver::SlotInit> slots(kSlots);
  for (auto& s : slots) {
    s.params = ideal_gas(1.4);
    s.vf.assign(kN * kN, 0.0f);
    s.density.assign(kN * kN, 1.0f);
    s.energy.assign(kN * kN, 2.5f);
  }
  slots[b].params = ideal_gas(5.0 / 3.0);
  std::vector<float> u(kN * kN), v(kN * kN);
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * kN + i;
      // Disk fraction of the cell from 4 x 4 sub-samples: mixed cells along the edge.
      int inside = 0;
      for (int sj = 0; sj < 4; ++sj)
        for (int si = 0; si < 4; ++si) {
          const double x = (i + (si + 0.5) / 4) / kN, y = (j + (sj + 0.5) / 4) / kN;
          inside += std::hypot(x - 0.45, y - 0.5) < 0.25;
        }
      const float f = inside / 16.0f;
      slots[a].vf[k] = 1.0f - f;
      slots[a].density[k] = 0.125f;
      slots[a].energy[k] = 2.0f;
      slots[b].vf[k] = f;
      slots[b].energy[k] = 1.5f;
      u[k] = f > 0.5f ? 0.4f : -0.1f;
      v[k] = f > 0.5f ? 0.15f : 0.0f;
    }
  return Solver(g, std::move(slots), u, v, Boundary::kSymmetry, Boundary::kSymmetry,
                Boundary::kSymmetry, Boundary::kSymmetry, 0.0, 0.0, TimestepControl::summed(0.5));
}

struct Placement {
  std::size_t a, b;
};

TEST(RemapSlots, AMaterialRemapsTheSameInAnySlot) {
  static_assert(CellFields::kMaskedSlots == 16, "the placements below straddle the mask limit");
  const Placement reference{0, 1};
  // The slot order is kept: it is the order of the sums over the slots.
  const Placement others[] = {{16, 17}, {3, 16}, {2, 17}};
  constexpr int kSteps = 40;
  Solver ref = two_gases_in_slots(reference.a, reference.b);
  const double mass0 = ref.balance().mass;
  for (int k = 0; k < kSteps; ++k) ref.step(1e30);
  // A closed box (symmetry on every side) keeps its mass, less the slivers the remap removes
  // (counted); tolerance: round-off of 40 steps.
  EXPECT_NEAR(ref.balance().mass + ref.removed_mass(), mass0, 1e-12 * mass0);
  EXPECT_LT(ref.removed_mass(), 1e-6 * mass0);
  const auto& g = ref.grid();
  // The scene exercises the mixed-cell path: cells holding both gases remain.
  int mixed = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      mixed += ref.slots()[0].vol[g.c(i, j)] > 0 && ref.slots()[1].vol[g.c(i, j)] > 0;
  EXPECT_GT(mixed, 20);
  for (const Placement& p : others) {
    Solver s = two_gases_in_slots(p.a, p.b);
    for (int k = 0; k < kSteps; ++k) s.step(1e30);
    // Exact equality: every sum over the slots meets the empty slots as exact zeros.
    EXPECT_EQ(s.time(), ref.time()) << p.a << "," << p.b;
    EXPECT_EQ(s.nodes().u, ref.nodes().u) << p.a << "," << p.b;
    EXPECT_EQ(s.nodes().v, ref.nodes().v) << p.a << "," << p.b;
    for (const auto& [mine, theirs] : {std::pair{p.a, reference.a}, std::pair{p.b, reference.b}}) {
      EXPECT_EQ(s.slots()[mine].vol, ref.slots()[theirs].vol) << "slot " << mine;
      EXPECT_EQ(s.slots()[mine].rho, ref.slots()[theirs].rho) << "slot " << mine;
      EXPECT_EQ(s.slots()[mine].e, ref.slots()[theirs].e) << "slot " << mine;
    }
  }
}

}  // namespace
}  // namespace mesoshock::solver
