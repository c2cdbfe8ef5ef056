#include "inputs/deck_units.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace adam {
namespace {

// Size of each unit in SI; exact by definition (1 ft = 0.3048 m, 1 lbm = 0.45359237 kg,
// 1 lbf = 1 lbm * 9.80665 m/s^2), the slug and the lbf*s^2/in follow from lbf, ft and in.
constexpr double kPoundForceN = 4.4482216152605;
using Scales = std::vector<std::pair<std::string, double>>;
const Scales kLengths = {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {"ft", 0.3048}, {"in", 0.0254}};
const Scales kMasses = {{"kg", 1.0},
                        {"g", 1e-3},
                        {"t", 1e3},
                        {"slug", kPoundForceN / 0.3048},
                        {"lbf*s^2/in", kPoundForceN / 0.0254},
                        {"lbm", 0.45359237}};
const Scales kTimes = {{"s", 1.0}, {"ms", 1e-3}};
const Scales kForces = {{"N", 1.0}, {"kN", 1e3}, {"lbf", kPoundForceN}, {"kip", 1e3 * kPoundForceN}};
// Consistency is a matter of definitions, not measurement; 1e-6 forgives a rounded constant.
constexpr double kConsistencyTolerance = 1e-6;

const Scales& ScalesOf(const std::string& quantity) {
  if (quantity == "length") return kLengths;
  if (quantity == "mass") return kMasses;
  if (quantity == "time") return kTimes;
  if (quantity == "force") return kForces;
  throw std::invalid_argument("unit quantity '" + quantity +
                              "' is not one of length, mass, time, force");
}

double SiScale(const std::string& quantity, const std::string& unit) {
  for (const auto& [name, scale] : ScalesOf(quantity)) {
    if (name == unit) return scale;
  }
  throw std::invalid_argument("unknown " + quantity + " unit '" + unit + "'");
}

UnitSystem MakeSystem(std::string name, std::string length, std::string mass, std::string time,
                      std::string force) {
  UnitSystem units;
  units.name = std::move(name);
  units.length = std::move(length);
  units.mass = std::move(mass);
  units.time = std::move(time);
  units.force = std::move(force);
  return units;
}

}  // namespace

const std::vector<UnitSystem>& NamedUnitSystems() {
  static const std::vector<UnitSystem> systems = {
      MakeSystem("SI", "m", "kg", "s", "N"),
      MakeSystem("ft-slug-s", "ft", "slug", "s", "lbf"),
      MakeSystem("in-lbf-s", "in", "lbf*s^2/in", "s", "lbf"),
      MakeSystem("mm-t-s", "mm", "t", "s", "N"),
  };
  return systems;
}

std::vector<std::string> KnownUnits(const std::string& quantity) {
  std::vector<std::string> names;
  for (const auto& entry : ScalesOf(quantity)) names.push_back(entry.first);
  return names;
}

std::string DescribeInconsistentUnits(const UnitSystem& units) {
  const double force = SiScale("force", units.force);
  const double time = SiScale("time", units.time);
  const double derived = SiScale("mass", units.mass) * SiScale("length", units.length) / (time * time);
  if (std::abs(force - derived) <= kConsistencyTolerance * force) return "";
  std::ostringstream sentence;
  sentence << "1 " << units.force << " = " << force << " N but 1 " << units.mass << "*"
           << units.length << "/" << units.time << "^2 = " << derived
           << " N; the force unit must equal mass * length / time^2";
  return sentence.str();
}

SiScales SiScalesOf(const UnitSystem& units) {
  return {SiScale("length", units.length), SiScale("mass", units.mass),
          SiScale("time", units.time)};
}

}  // namespace adam
