#include "solver/state_compare.hpp"

#include <algorithm>

namespace mesoshock::solver {
std::int64_t compare_state(const Solver& a, const Solver& b, std::string* first,
                           FluxEntries fluxes) {
  if (a.slots().size() != b.slots().size()) {
    if (first) *first = "slot count";
    return 1;
  }
  std::int64_t diff = 0;
  auto note = [&](const std::string& name, std::int64_t d) {
    if (d > 0 && first && first->empty()) *first = name;
    diff += d;
  };
  // b's arrays in the order the same walk gives a's.
  auto arrays_of = [](auto&& walk) {
    std::vector<const std::vector<double>*> out;
    walk([&](const std::string&, const std::vector<double>& v) { out.push_back(&v); });
    return out;
  };
  const auto& mask = a.cells().flux_slots;
  for (std::size_t m = 0; m < a.slots().size(); ++m) {
    const std::string prefix = "slot" + std::to_string(m) + ".";
    const auto in_b = arrays_of([&](auto&& f) { for_each_slot_array(b.slots()[m], prefix, f); });
    std::size_t k = 0;
    for_each_slot_array(a.slots()[m], prefix, [&](const std::string& name, const auto& v) {
      const std::vector<double>& w = *in_b[k++];
      const bool is_flux = name.compare(prefix.size(), 2, "f_") == 0;
      if (fluxes == FluxEntries::kEvery || !is_flux || v.size() != w.size() ||
          mask.size() != v.size() || m >= CellFields::kMaskedSlots) {
        note(name, count_diff(v, w));
        return;
      }
      std::int64_t d = 0;
      for (std::size_t i = 0; i < v.size(); ++i)
        if (((mask[i] >> m) & 1u) != 0 && !same_bits(v[i], w[i])) ++d;
      note(name, d);
    });
  }
  const auto mesh_b = arrays_of([&](auto&& f) { for_each_mesh_array(b, f); });
  std::size_t k = 0;
  for_each_mesh_array(
      a, [&](const std::string& name, const auto& v) { note(name, count_diff(v, *mesh_b[k++])); });
  note("cell.open", count_diff(a.cells().open, b.cells().open));
  note("cell.pure_slot", count_diff(a.cells().pure_slot, b.cells().pure_slot));
  note("cell.flux_slots", count_diff(a.cells().flux_slots, b.cells().flux_slots));
  if (!same_bits(a.time(), b.time()) || a.steps() != b.steps()) note("time", 1);
  const Balance ba = a.balance(), bb = b.balance();
  const double xa[] = {ba.mass,    ba.internal,  ba.kinetic,
                       ba.mass_in, ba.energy_in, ba.energy_exchanged};
  const double xb[] = {bb.mass,    bb.internal,  bb.kinetic,
                       bb.mass_in, bb.energy_in, bb.energy_exchanged};
  const char* names[] = {"balance.mass",    "balance.internal",  "balance.kinetic",
                         "balance.mass_in", "balance.energy_in", "balance.energy_exchanged"};
  for (int i = 0; i < 6; ++i)
    if (!same_bits(xa[i], xb[i])) note(names[i], 1);
  return diff;
}

}  // namespace mesoshock::solver
