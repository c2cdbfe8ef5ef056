// Unit systems (inputs/deck_units.h).
#include "inputs/deck_units.h"

#include <gtest/gtest.h>

namespace adam {
namespace {

// Every named system must itself pass the consistency check; this verifies the slug and
// the lbf*s^2/in against the exact definitions of the foot, the inch and the pound-force.
TEST(DeckUnits, NamedSystemsAreConsistent) {
  ASSERT_EQ(NamedUnitSystems().size(), 4u);
  for (const UnitSystem& units : NamedUnitSystems()) {
    EXPECT_EQ(DescribeInconsistentUnits(units), "") << units.name;
  }
  EXPECT_EQ(NamedUnitSystems()[0].name, "SI");
  EXPECT_EQ(NamedUnitSystems()[1].mass, "slug");
}

TEST(DeckUnits, DetectsPoundMassWithPoundForce) {
  UnitSystem units;
  units.length = "ft";
  units.mass = "lbm";
  units.force = "lbf";
  // 1 lbm ft/s^2 = 0.45359237 * 0.3048 N = 0.138254954376 N, a poundal, not 1 lbf.
  EXPECT_EQ(DescribeInconsistentUnits(units),
            "1 lbf = 4.44822 N but 1 lbm*ft/s^2 = 0.138255 N; the force unit must equal mass * "
            "length / time^2");
  units.force = "N";
  units.length = "mm";
  units.mass = "kg";
  EXPECT_NE(DescribeInconsistentUnits(units), "");
  EXPECT_THROW(DescribeInconsistentUnits(UnitSystem{"x", "furlong", "kg", "s", "N"}),
               std::invalid_argument);
}

}  // namespace
}  // namespace adam
