// Particle map conversions. See particle_map.hpp.
#include "particle_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mesoshock::service {

v1::ParticleMap particle_map_to_proto(const std::string& id, const FieldSnapshot& s) {
  const auto it = std::find(s.names.begin(), s.names.end(), "material");
  if (it == s.names.end()) throw std::runtime_error("the snapshot has no material field");
  const std::vector<float>& m = s.values.at(static_cast<size_t>(it - s.names.begin()));
  const size_t cells = static_cast<size_t>(s.nx) * static_cast<size_t>(s.ny);
  if (s.nx <= 0 || s.ny <= 0 || m.size() != cells)
    throw std::runtime_error("the material field is not nx*ny values");
  v1::ParticleMap out;
  out.set_id(id);
  out.set_nx(s.nx);
  out.set_ny(s.ny);
  out.set_dx_um(s.dx * 1e6);
  out.set_dy_um(s.dy * 1e6);
  out.set_time_us(s.time_s * 1e6);
  std::string bytes(cells, '\0');
  for (size_t k = 0; k < cells; ++k) {
    // The solver writes slot + 1 (at most 17 materials in a scene): a float holding a whole
    // number. Anything else means the file is not what the engine wrote.
    const float v = m[k];
    if (!(v >= 0.0f && v <= 255.0f) || v != std::floor(v)) {
      throw std::runtime_error("material value " + std::to_string(v) + " at cell " +
                               std::to_string(k) + " is not a whole number in [0, 255]");
    }
    bytes[k] = static_cast<char>(static_cast<unsigned char>(v));
  }
  out.set_material(std::move(bytes));
  return out;
}

FieldSnapshot particle_map_from_proto(const v1::ParticleMap& m) {
  if (m.nx() <= 0 || m.ny() <= 0)
    throw std::invalid_argument("particle map of " + m.id() + ": nx and ny must be > 0 (got " +
                                std::to_string(m.nx()) + " x " + std::to_string(m.ny()) + ")");
  const size_t cells = static_cast<size_t>(m.nx()) * static_cast<size_t>(m.ny());
  if (m.material().size() != cells)
    throw std::invalid_argument("particle map of " + m.id() + ": " +
                                std::to_string(m.material().size()) +
                                " material values, expected nx*ny = " + std::to_string(cells));
  FieldSnapshot s;
  s.time_s = m.time_us() * 1e-6;
  s.nx = m.nx();
  s.ny = m.ny();
  s.dx = m.dx_um() * 1e-6;
  s.dy = m.dy_um() * 1e-6;
  s.names = {"material"};
  s.values.emplace_back(cells);
  for (size_t k = 0; k < cells; ++k)
    s.values[0][k] = static_cast<float>(static_cast<unsigned char>(m.material()[k]));
  return s;
}

}  // namespace mesoshock::service
