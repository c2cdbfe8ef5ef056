#include "models/standard_atmosphere.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace adam {
namespace {

// The standard's defining constants (NOAA-S/T 76-1562, Table 2 and Section 1.2).
constexpr double kGravity = 9.80665;              // g0 [m/s^2]
constexpr double kEarthRadiusM = 6356766.0;       // r0 [m]
constexpr double kGasConstant = 8.31432e3;        // R* [J/(kmol K)], as the standard defines it
constexpr double kMolecularWeight = 28.9644;      // M0 [kg/kmol]
constexpr double kRatioOfSpecificHeats = 1.4;     // gamma
constexpr double kSeaLevelPressurePa = 101325.0;  // P0
constexpr double kSeaLevelTemperatureK = 288.15;  // T0

struct Layer {
  double base_geopotential_m;   // H_b
  double lapse_k_per_m;         // L_M,b (molecular-scale temperature gradient)
};
// Table 4 of the standard: H_b [km'] and L_M,b [K/km'] up to 84.852 km'.
constexpr Layer kLayers[] = {{0.0, -6.5e-3},     {11000.0, 0.0},  {20000.0, 1.0e-3},
                             {32000.0, 2.8e-3},  {47000.0, 0.0},  {51000.0, -2.8e-3},
                             {71000.0, -2.0e-3}, {84852.0, 0.0}};
constexpr int kNumLayers = sizeof(kLayers) / sizeof(kLayers[0]) - 1;  // the last is the top
constexpr double kHydrostatic = kGravity * kMolecularWeight / kGasConstant;  // g0 M0 / R* [K/m]

// Temperature and pressure at geopotential H inside a layer, from its base values.
void WithinLayer(const Layer& layer, double base_t, double base_p, double h, double* t,
                 double* p) {
  const double dh = h - layer.base_geopotential_m;
  if (layer.lapse_k_per_m == 0.0) {
    *t = base_t;
    *p = base_p * std::exp(-kHydrostatic * dh / base_t);
  } else {
    *t = base_t + layer.lapse_k_per_m * dh;
    *p = base_p * std::pow(base_t / *t, kHydrostatic / layer.lapse_k_per_m);
  }
}

}  // namespace

AtmosphereState StandardAtmosphere(double geometric_altitude_m) {
  if (!std::isfinite(geometric_altitude_m) || geometric_altitude_m < 0.0 ||
      geometric_altitude_m > kStandardAtmosphereTopM) {
    throw std::invalid_argument("StandardAtmosphere: altitude " +
                                std::to_string(geometric_altitude_m) +
                                " m is outside 0 .. 86000 m");
  }
  const double h = kEarthRadiusM * geometric_altitude_m / (kEarthRadiusM + geometric_altitude_m);
  double t = kSeaLevelTemperatureK, p = kSeaLevelPressurePa;
  int b = 0;
  // Base values of each layer follow from the one below: the standard's Table 4 pressures are
  // this same recursion, rounded.
  while (b + 1 < kNumLayers && h > kLayers[b + 1].base_geopotential_m) {
    WithinLayer(kLayers[b], t, p, kLayers[b + 1].base_geopotential_m, &t, &p);
    ++b;
  }
  AtmosphereState state;
  WithinLayer(kLayers[b], t, p, h, &state.temperature_k, &state.pressure_pa);
  state.density_kg_m3 =
      state.pressure_pa * kMolecularWeight / (kGasConstant * state.temperature_k);
  state.speed_of_sound_m_s =
      std::sqrt(kRatioOfSpecificHeats * kGasConstant * state.temperature_k / kMolecularWeight);
  return state;
}

double FlightAtmosphere::TrueFromEquivalent(double eas) const {
  return eas * std::sqrt(sea_level_density / density);
}

double FlightAtmosphere::EquivalentFromTrue(double tas) const {
  return tas * std::sqrt(density / sea_level_density);
}

FlightAtmosphere AtmosphereAt(double altitude, const SiScales& scales) {
  const AtmosphereState si = StandardAtmosphere(altitude * scales.length_m);
  const double density_scale = scales.mass_kg / std::pow(scales.length_m, 3);
  const double speed_scale = scales.length_m / scales.time_s;
  const double pressure_scale = scales.mass_kg / (scales.length_m * scales.time_s * scales.time_s);
  FlightAtmosphere a;
  a.altitude = altitude;
  a.density = si.density_kg_m3 / density_scale;
  a.speed_of_sound = si.speed_of_sound_m_s / speed_scale;
  a.sea_level_density = StandardAtmosphere(0.0).density_kg_m3 / density_scale;
  a.temperature_k = si.temperature_k;
  a.pressure = si.pressure_pa / pressure_scale;
  return a;
}

const char* ToString(SpeedKind kind) {
  switch (kind) {
    case SpeedKind::kTrue: return "tas";
    case SpeedKind::kEquivalent: return "eas";
    case SpeedKind::kMach: return "mach";
  }
  return "?";
}

double TrueAirspeed(double value, SpeedKind kind, const FlightAtmosphere& atmosphere) {
  switch (kind) {
    case SpeedKind::kTrue: return value;
    case SpeedKind::kEquivalent: return atmosphere.TrueFromEquivalent(value);
    case SpeedKind::kMach: return atmosphere.TrueFromMach(value);
  }
  throw std::invalid_argument("TrueAirspeed: unknown SpeedKind");
}

}  // namespace adam
