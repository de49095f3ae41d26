// Youngs' PLIC geometry: the closed forms and their inverse, and strip fractions with known
// answers.
#include "solver/plic.hpp"

#include <gtest/gtest.h>

namespace mesoshock::solver {
namespace {

TEST(Plic, InverseRecoversFraction) {
  for (double m1 : {0.0, 0.1, 0.3, 0.5}) {
    for (double f = 0.01; f < 1.0; f += 0.07) {
      const double a = plic_alpha_unit(m1, 1 - m1, f);
      // Closed forms both ways: exact up to round-off.
      EXPECT_NEAR(plic_fraction_unit(m1, 1 - m1, a), f, 1e-12) << m1 << " " << f;
    }
  }
}

TEST(Plic, VerticalInterfaceStripIsExact) {
  // Material fills x < 0.4 of the cell (normal +x); a strip of width 0.3 at the +x face holds
  // none of it, one at the -x face holds all of it, a strip of width 0.8 at +x holds 0.2/0.8.
  EXPECT_NEAR(plic_strip_fraction(0.4, 1.0, 0.0, 0.3, true), 0.0, 1e-14);
  EXPECT_NEAR(plic_strip_fraction(0.4, 1.0, 0.0, 0.3, false), 1.0, 1e-14);
  EXPECT_NEAR(plic_strip_fraction(0.4, 1.0, 0.0, 0.8, true), 0.25, 1e-14);
}

TEST(Plic, DiagonalInterfaceStrip) {
  // Half the cell below the diagonal x + y = 1 (normal (1,1)): the strip x in [0.5, 1] holds
  // the triangle of area 1/8 out of 1/2.
  EXPECT_NEAR(plic_strip_fraction(0.5, 1.0, 1.0, 0.5, true), 0.25, 1e-14);
  // And the strip x in [0, 0.5] the remaining 3/8 out of 1/2.
  EXPECT_NEAR(plic_strip_fraction(0.5, 1.0, 1.0, 0.5, false), 0.75, 1e-14);
}

}  // namespace
}  // namespace mesoshock::solver
