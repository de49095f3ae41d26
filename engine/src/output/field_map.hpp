#pragma once
// A cell field drawn as a map with axes in µm: the material map (each particle slot its colour,
// void black, the piston grey) or a scalar field in a colour scale with its bar.
#include <string>

#include "mesoshock/figures.hpp"
#include "output/canvas.hpp"

namespace mesoshock::output {

// Rows of the snapshot a map shows: the bed, with at most half a diameter (or 4 rows) of the
// piston layer below it and one row above it.
struct MapRows {
  int j0 = 0, j1 = 0;  // inclusive
};
MapRows map_rows(const FieldSnapshot& s, const FigureContext& ctx);

// Width over height of the shown part of the map (physical, µm/µm).
double map_aspect(const FieldSnapshot& s, const FigureContext& ctx);

enum class MapKind { kMaterial, kPlasticStrain };

// Draws the map into panel with text of fs px: title on top, the map at its true aspect, axes
// in µm, the shock direction as an arrow on the right (and the colour bar for a scalar field).
// Returns where the map's cells landed.
Rect draw_field_map(const Canvas& c, const Rect& panel, const FieldSnapshot& s,
                    const FigureContext& ctx, MapKind kind, const std::string& title, double fs);

// The field named `name` of s (throws std::runtime_error naming it when absent or mis-sized).
const std::vector<float>& field(const FieldSnapshot& s, const std::string& name);

}  // namespace mesoshock::output
