#pragma once
// The boundary condition of a mesh side, as the solver applies it and a scene names it.

namespace mesoshock {

// kSymmetry: a reflecting wall (mirror ghost cells, zero normal velocity); kTransmitting: an
// open side (copied ghost cells; at the top, the impedance pressure of an outgoing wave);
// kPiston: the bottom driven at the piston velocity of eq (14).
enum class Boundary { kSymmetry, kTransmitting, kPiston };

}  // namespace mesoshock
