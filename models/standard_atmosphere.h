#pragma once
// The U.S. Standard Atmosphere, 1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562), from sea level to
// 86 km geometric (84.852 km geopotential): seven layers of linear temperature in geopotential
// altitude H = r0 Z / (r0 + Z), hydrostatic pressure, the perfect-gas density and the speed of
// sound a = sqrt(gamma R T / M0). Above 86 km the standard's molecular weight varies and this
// model does not go there.
//
// Flight speeds are one true airspeed V (TAS) seen three ways: V itself, the equivalent airspeed
// V_E = V sqrt(rho / rho0) (EAS, rho0 the sea-level density) and the Mach number M = V / a.
#include <string>

namespace adam {

// Atmospheric properties in SI units.
struct AtmosphereState {
  double temperature_k = 0.0;
  double pressure_pa = 0.0;
  double density_kg_m3 = 0.0;
  double speed_of_sound_m_s = 0.0;
};

// The highest geometric altitude [m] the model covers.
constexpr double kStandardAtmosphereTopM = 86000.0;

// At geometric altitude [m], from 0 to kStandardAtmosphereTopM. Throws
// std::invalid_argument outside that range or for a non-finite altitude.
AtmosphereState StandardAtmosphere(double geometric_altitude_m);

// SI size of one deck unit of length [m], mass [kg] and time [s] (inputs/deck_units.h gives
// them from the deck's unit names): adam never converts the deck, so the atmosphere comes to it.
struct SiScales {
  double length_m = 1.0, mass_kg = 1.0, time_s = 1.0;
};

// The atmosphere at one altitude in the deck's units.
struct FlightAtmosphere {
  double altitude = 0.0;        // geometric [L]
  double density = 0.0;         // [M/L^3]
  double speed_of_sound = 0.0;  // [L/T]
  double sea_level_density = 0.0;  // rho0 [M/L^3], for EAS
  double temperature_k = 0.0;   // [K]
  double pressure = 0.0;        // [F/L^2]

  double TrueFromEquivalent(double eas) const;
  double EquivalentFromTrue(double tas) const;
  double TrueFromMach(double mach) const { return mach * speed_of_sound; }
  double MachFromTrue(double tas) const { return tas / speed_of_sound; }
};
FlightAtmosphere AtmosphereAt(double altitude, const SiScales& scales);

// How a speed is given: true airspeed, equivalent airspeed (both [L/T]) or a Mach number.
enum class SpeedKind { kTrue, kEquivalent, kMach };
// "tas", "eas", "mach": the deck's names.
const char* ToString(SpeedKind kind);
// The true airspeed [L/T] of `value` given as `kind` at `atmosphere`.
double TrueAirspeed(double value, SpeedKind kind, const FlightAtmosphere& atmosphere);

}  // namespace adam
