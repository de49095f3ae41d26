// Material slots for the particles. Each particle is its own material in the paper's multi-material
// Eulerian code; a slot shared by non-touching particles keeps the number of materials per mesh
// small while particles in contact still have an interface between them. DSatur (Brelaz 1979):
// colour next the disk with the most distinct colours among its neighbours (ties: most
// neighbours, then lowest index, so the result is deterministic), with the smallest free colour.
#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <vector>

#include "scene/scene_internal.hpp"

namespace mesoshock::scene {
namespace {

// Pairs of disks whose surfaces are closer than gap, either in the final bed or in the deposited
// packing (centres / s, see colour_disks), found through a bucket grid that covers both reaches.
std::vector<std::vector<int>> contact_graph(const std::vector<Disk>& disks, double gap, double s) {
  const size_t n = disks.size();
  std::vector<std::vector<int>> adj(n);
  if (n == 0) return adj;
  double rmax = 0, xmin = disks[0].x, ymin = disks[0].y, xmax = xmin, ymax = ymin;
  for (const Disk& d : disks) {
    rmax = std::max(rmax, d.r);
    xmin = std::min(xmin, d.x), xmax = std::max(xmax, d.x);
    ymin = std::min(ymin, d.y), ymax = std::max(ymax, d.y);
  }
  const double cell = std::max(std::max(s, 1.0) * (2 * rmax + gap), 1e-300);
  const int gx = static_cast<int>((xmax - xmin) / cell) + 1;
  const int gy = static_cast<int>((ymax - ymin) / cell) + 1;
  std::vector<std::vector<int>> grid(static_cast<size_t>(gx) * gy);
  auto cell_of = [&](const Disk& d) {
    return std::pair{std::min(gx - 1, static_cast<int>((d.x - xmin) / cell)),
                     std::min(gy - 1, static_cast<int>((d.y - ymin) / cell))};
  };
  for (size_t k = 0; k < n; ++k) {
    auto [i, j] = cell_of(disks[k]);
    grid[static_cast<size_t>(j) * gx + i].push_back(static_cast<int>(k));
  }
  for (size_t k = 0; k < n; ++k) {
    const Disk& a = disks[k];
    auto [i0, j0] = cell_of(a);
    for (int j = std::max(0, j0 - 1); j <= std::min(gy - 1, j0 + 1); ++j)
      for (int i = std::max(0, i0 - 1); i <= std::min(gx - 1, i0 + 1); ++i)
        for (int q : grid[static_cast<size_t>(j) * gx + i]) {
          if (static_cast<size_t>(q) <= k) continue;
          const Disk& b = disks[q];
          const double dist = std::hypot(a.x - b.x, a.y - b.y);
          if (std::min(dist, dist / s) - a.r - b.r < gap) {
            adj[k].push_back(q);
            adj[q].push_back(static_cast<int>(k));
          }
        }
  }
  for (auto& l : adj) std::sort(l.begin(), l.end());
  return adj;
}

}  // namespace

int colour_disks(std::vector<Disk>& disks, double gap, double scale_factor) {
  const size_t n = disks.size();
  if (n == 0) return 0;
  const auto adj = contact_graph(disks, gap, scale_factor);
  std::vector<int> colour(n, -1);
  std::vector<std::vector<int>> seen(n);  // distinct neighbour colours, sorted
  // Max-priority on (saturation, degree, -index): the set's last element is the next disk.
  using Key = std::tuple<int, int, int>;
  std::set<Key> queue;
  auto key = [&](size_t k) {
    return Key{static_cast<int>(seen[k].size()), static_cast<int>(adj[k].size()),
               -static_cast<int>(k)};
  };
  for (size_t k = 0; k < n; ++k) queue.insert(key(k));
  int n_colours = 0;
  while (!queue.empty()) {
    const size_t k = static_cast<size_t>(-std::get<2>(*queue.rbegin()));
    queue.erase(std::prev(queue.end()));
    int c = 0;  // smallest colour absent from the sorted list
    for (int used : seen[k]) {
      if (used == c)
        ++c;
      else if (used > c)
        break;
    }
    colour[k] = c;
    n_colours = std::max(n_colours, c + 1);
    for (int q : adj[k]) {
      if (colour[q] >= 0) continue;
      auto it = std::lower_bound(seen[q].begin(), seen[q].end(), c);
      if (it != seen[q].end() && *it == c) continue;
      queue.erase(key(q));
      seen[q].insert(it, c);
      queue.insert(key(q));
    }
  }
  for (size_t k = 0; k < n; ++k) disks[k].slot = colour[k];
  return n_colours;
}

}  // namespace mesoshock::scene
