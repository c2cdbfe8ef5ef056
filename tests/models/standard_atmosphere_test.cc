#include "models/standard_atmosphere.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace adam {
namespace {

// U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562), Table I (geometric altitude, SI units):
// temperature, pressure, density and speed of sound as the standard prints them (5 or 6
// significant figures).
struct TableRow {
  double z_m, t_k, p_pa, rho_kg_m3, a_m_s;
};
constexpr TableRow kTable[] = {
    {0.0, 288.150, 1.01325e5, 1.2250, 340.294},
    {1000.0, 281.651, 8.98763e4, 1.11166, 336.435},
    {5000.0, 255.676, 5.40482e4, 7.36429e-1, 320.545},
    {10000.0, 223.252, 2.64999e4, 4.13510e-1, 299.532},
    {11000.0, 216.774, 2.26999e4, 3.64801e-1, 295.154},
    {15000.0, 216.650, 1.21118e4, 1.94755e-1, 295.069},
    {20000.0, 216.650, 5.52929e3, 8.89097e-2, 295.069},
    {32000.0, 228.490, 8.89063e2, 1.35551e-2, 303.025},
};
// The printed tables round to 6 figures; the temperature to 1 mK.
constexpr double kRelativeTolerance = 2e-5;
constexpr double kTemperatureToleranceK = 1.5e-3;

TEST(StandardAtmosphere, MatchesTheStandardsTable) {
  for (const TableRow& row : kTable) {
    SCOPED_TRACE("Z = " + std::to_string(row.z_m) + " m");
    const AtmosphereState dut = StandardAtmosphere(row.z_m);
    EXPECT_NEAR(dut.temperature_k, row.t_k, kTemperatureToleranceK);
    EXPECT_NEAR(dut.pressure_pa / row.p_pa, 1.0, kRelativeTolerance);
    EXPECT_NEAR(dut.density_kg_m3 / row.rho_kg_m3, 1.0, kRelativeTolerance);
    EXPECT_NEAR(dut.speed_of_sound_m_s / row.a_m_s, 1.0, kRelativeTolerance);
  }
}

// Table 4 of the standard: the pressure P_b at the base of each layer, at geopotential H_b,
// which the layers' recursion must reproduce up to 71 km'.
TEST(StandardAtmosphere, ReproducesTheLayerBasePressures) {
  constexpr double kEarthRadiusM = 6356766.0;
  constexpr double kBase[][2] = {{11000.0, 22632.06}, {20000.0, 5474.889}, {32000.0, 868.0187},
                                 {47000.0, 110.9063}, {51000.0, 66.93887}, {71000.0, 3.956420}};
  for (const auto& [h, p] : kBase) {
    const double z = kEarthRadiusM * h / (kEarthRadiusM - h);
    EXPECT_NEAR(StandardAtmosphere(z).pressure_pa / p, 1.0, 1e-6) << "H = " << h << " m'";
  }
}

TEST(StandardAtmosphere, RefusesAltitudesOutsideItsRange) {
  EXPECT_THROW(StandardAtmosphere(-1.0), std::invalid_argument);
  EXPECT_THROW(StandardAtmosphere(86001.0), std::invalid_argument);
  EXPECT_THROW(StandardAtmosphere(NAN), std::invalid_argument);
}

TEST(FlightAtmosphere, ComesInTheDecksUnits) {
  // ft-slug-s: 1 ft = 0.3048 m, 1 slug = 14.5939 kg. At 10000 ft the standard's English table
  // gives rho = 1.7556e-3 slug/ft^3 and a = 1077.4 ft/s.
  const SiScales feet{0.3048, 4.4482216152605 / 0.3048, 1.0};
  const FlightAtmosphere dut = AtmosphereAt(10000.0, feet);
  EXPECT_NEAR(dut.density / 1.7556e-3, 1.0, 1e-4);
  EXPECT_NEAR(dut.speed_of_sound / 1077.4, 1.0, 1e-4);
  EXPECT_NEAR(dut.sea_level_density / 2.3769e-3, 1.0, 1e-4);
}

TEST(FlightAtmosphere, ConvertsBetweenTrueEquivalentAndMach) {
  const FlightAtmosphere dut = AtmosphereAt(8000.0, SiScales{});
  const double tas = 250.0;
  // V_E = V sqrt(sigma), sigma = rho / rho0 = 0.42898 at 8 km (Table I: 5.25786e-1 / 1.225).
  EXPECT_NEAR(dut.EquivalentFromTrue(tas), tas * std::sqrt(5.25786e-1 / 1.2250), 1e-3);
  EXPECT_NEAR(TrueAirspeed(dut.EquivalentFromTrue(tas), SpeedKind::kEquivalent, dut), tas, 1e-9);
  EXPECT_NEAR(TrueAirspeed(0.8, SpeedKind::kMach, dut), 0.8 * 308.11, 0.8 * 308.11 * 2e-5);
  EXPECT_DOUBLE_EQ(TrueAirspeed(tas, SpeedKind::kTrue, dut), tas);
}

}  // namespace
}  // namespace adam
