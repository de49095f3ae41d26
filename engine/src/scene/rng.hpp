#pragma once
// Deterministic random numbers for scene generation. std::mt19937_64 is specified bit for bit by
// the standard, but std::uniform_real_distribution is not (libraries differ), so doubles are
// built from the top 53 bits here: the same seed gives the same packing everywhere.
#include <cstdint>
#include <random>

namespace mesoshock::scene {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // Uniform on [0, 1): 53 random mantissa bits times 2^-53.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace mesoshock::scene
