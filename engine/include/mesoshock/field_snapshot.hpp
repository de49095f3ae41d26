#pragma once
#include <string>
#include <vector>

namespace mesoshock {

// Cell-centred fields of a uniform nx x ny mesh at one time; each field has nx*ny values,
// index j*nx + i, j along the shock direction.
struct FieldSnapshot {
  double time_s = 0;
  int nx = 0, ny = 0;
  double dx = 0, dy = 0;                   // m
  std::vector<std::string> names;          // e.g. density, pressure, material, velocity_y
  std::vector<std::vector<float>> values;  // one per name
};

}  // namespace mesoshock
