#pragma once
// Youngs' piecewise-linear interface calculation (PLIC, Youngs 1982): the interface in a mixed
// cell is a straight line normal to the volume-fraction gradient, placed so the cell holds the
// right volume. The fraction of a flux strip that is the material follows exactly, so material
// boundaries are transported without numerical diffusion of the volume fractions.
namespace mesoshock::solver {

// Fraction of the unit square below the line m1 x + m2 y = alpha (m1, m2 >= 0, m1 + m2 = 1),
// after Scardovelli and Zaleski's closed forms; alpha outside [0, 1] clamps to 0 or 1.
double plic_fraction_unit(double m1, double m2, double alpha);
// Inverse: alpha giving fraction f of the unit square.
double plic_alpha_unit(double m1, double m2, double f);

// Fraction of a flux strip that is material. The donor cell (unit square in its own
// coordinates) holds volume fraction f with interface normal (nx, ny) in unit-cell coordinates
// pointing out of the material (towards decreasing volume fraction). The strip is the part of
// the cell with x in [1 - w, 1] (flux out of the +x face) when positive_side, else [0, w].
// Sweeps in y call it with the coordinates swapped.
double plic_strip_fraction(double f, double nx, double ny, double w, bool positive_side);

}  // namespace mesoshock::solver
