#include "inputs/deck_writer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "inputs/deck_units.h"
#include "inputs/matrix_source.h"

namespace adam {
namespace {

namespace fs = std::filesystem;

// Values per line in long flow lists (reduced frequencies, speeds), to keep lines readable.
constexpr int kValuesPerLine = 8;

// A YAML double-quoted scalar; its escapes are those of JSON, so any text survives.
std::string Quote(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': quoted += "\\\""; break;
      case '\\': quoted += "\\\\"; break;
      case '\n': quoted += "\\n"; break;
      case '\t': quoted += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escape[8];
          std::snprintf(escape, sizeof(escape), "\\x%02x", static_cast<unsigned char>(c));
          quoted += escape;
        } else {
          quoted += c;
        }
    }
  }
  return quoted + "\"";
}

std::string Number(double value) { return FormatRoundTrip(value); }

// A flow list [a, b, ...], wrapped after kValuesPerLine values with `indent` spaces.
template <typename T, typename Format>
std::string FlowList(const std::vector<T>& values, Format format, int indent) {
  std::string list = "[";
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) list += (i % kValuesPerLine == 0) ? ",\n" + std::string(indent, ' ') : ", ";
    list += format(values[i]);
  }
  return list + "]";
}

std::string Numbers(const std::vector<double>& values, int indent) {
  return FlowList(values, Number, indent);
}

std::string Names(const std::vector<std::string>& names) { return FlowList(names, Quote, 6); }

std::string Row(const Eigen::MatrixXd& matrix, Eigen::Index i) {
  std::vector<double> row(matrix.cols());
  for (Eigen::Index j = 0; j < matrix.cols(); ++j) row[j] = matrix(i, j);
  return Numbers(row, 8);
}

// `key:` followed by the matrix as one flow row per line, at two-space `indent`.
void WriteMatrix(std::ostream& out, const std::string& key, const Eigen::MatrixXd& matrix) {
  out << "  " << key << ":\n";
  for (Eigen::Index i = 0; i < matrix.rows(); ++i) out << "    - " << Row(matrix, i) << "\n";
}

bool HasNonZero(const Eigen::MatrixXd& matrix) {
  return matrix.size() > 0 && (matrix.array() != 0.0).any();
}

void WriteUnits(std::ostream& out, const UnitSystem& units) {
  for (const UnitSystem& named : NamedUnitSystems()) {
    if (named.name == units.name && named.length == units.length && named.mass == units.mass &&
        named.time == units.time && named.force == units.force) {
      out << "units: " << units.name << "\n";
      return;
    }
  }
  out << "units: {name: " << Quote(units.name) << ", length: " << Quote(units.length)
      << ", mass: " << Quote(units.mass) << ", time: " << Quote(units.time)
      << ", force: " << Quote(units.force) << "}\n";
}

void WriteStructure(std::ostream& out, const ModalStructure& structure) {
  out << "structure:\n";
  out << "  coordinates: " << Names(structure.coordinates) << "\n";
  if (!structure.coordinate_units.empty()) {
    out << "  coordinate_units: " << Names(structure.coordinate_units) << "\n";
  }
  WriteMatrix(out, "mass", structure.mass);
  WriteMatrix(out, "stiffness", structure.stiffness);
  if (HasNonZero(structure.damping)) WriteMatrix(out, "damping", structure.damping);
  if (structure.structural_damping.size() > 0) {
    const Eigen::VectorXd& g = structure.structural_damping;
    out << "  structural_damping: " << Numbers(std::vector<double>(g.data(), g.data() + g.size()), 4)
        << "\n";
  }
  if (structure.num_controls() == 0) return;
  out << "  control_surfaces: " << Names(structure.control_surfaces) << "\n";
  if (HasNonZero(structure.mass_sc)) WriteMatrix(out, "mass_sc", structure.mass_sc);
  if (HasNonZero(structure.damping_sc)) WriteMatrix(out, "damping_sc", structure.damping_sc);
  if (HasNonZero(structure.stiffness_sc)) WriteMatrix(out, "stiffness_sc", structure.stiffness_sc);
}

void WriteAerodynamics(std::ostream& out, const AeroelasticPlant& plant, const fs::path& deck) {
  out << "aerodynamics:\n";
  out << "  semichord: " << Number(plant.reference.semichord) << "\n";
  out << "  reference_area: " << Number(plant.reference.reference_area) << "\n";
  out << "  tables:\n";
  for (size_t i = 0; i < plant.tables.size(); ++i) {
    const AeroTable& table = plant.tables[i];
    const std::string csv = deck.stem().string() + "_gaf" + std::to_string(i) + ".csv";
    WriteCsvAeroTable((deck.parent_path() / csv).string(), table,
                      "Q(ik) of " + plant.name + " at Mach " + Number(table.mach) +
                          "; rows: coordinates, columns: coordinates then control surfaces");
    out << "    - mach: " << Number(table.mach) << "\n";
    out << "      reduced_frequencies: " << Numbers(table.reduced_frequencies, 8) << "\n";
    out << "      Q: {csv: " << Quote(csv) << "}\n";
  }
}

void WriteFits(std::ostream& out, const std::vector<FitSpec>& fits,
               const std::vector<AeroTable>& tables) {
  if (fits.empty()) return;
  out << "fits:\n";
  for (const FitSpec& fit : fits) {
    out << "  - name: " << Quote(fit.name) << "\n";
    out << "    kind: " << fit.kind << "\n";
    out << "    mach: " << Number(tables.at(fit.mach_index).mach) << "\n";
    if (fit.kind == "roger") {
      out << "    lags: " << Numbers(fit.lags, 6) << "\n";
      continue;
    }
    out << "    numerator_order: " << fit.numerator_order << "\n";
    out << "    denominator_order: " << fit.denominator_order << "\n";
    out << "    iterations: " << fit.iterations << "\n";
    if (fit.k_ranges.empty()) continue;
    out << "    k_ranges:\n";
    for (const auto& [lo, hi] : fit.k_ranges) {
      out << "      - [" << Number(lo) << ", " << Number(hi) << "]\n";
    }
  }
}

void WriteSimulation(std::ostream& out, const SimulationSpec& simulation) {
  out << "    - name: " << Quote(simulation.name) << "\n";
  out << "      fit: " << Quote(simulation.fit) << "\n";
  if (simulation.velocity) out << "      velocity: " << Number(*simulation.velocity) << "\n";
  if (simulation.flutter_fraction) {
    out << "      flutter_fraction: " << Number(*simulation.flutter_fraction) << "\n";
  }
  out << "      density: " << Number(simulation.density) << "\n";
  out << "      duration: " << Number(simulation.duration) << "\n";
  out << "      output_step: " << Number(simulation.output_step) << "\n";
  out << "      rtol: " << Number(simulation.rtol) << "\n";
  out << "      atol: " << Number(simulation.atol) << "\n";
  out << "      linear_solver: " << simulation.linear_solver << "\n";
  if (simulation.initial_conditions.empty()) return;
  out << "      initial_conditions:\n";
  for (const InitialCondition& condition : simulation.initial_conditions) {
    out << "        - {coordinate: " << Quote(condition.coordinate)
        << ", displacement: " << Number(condition.displacement)
        << ", velocity: " << Number(condition.velocity) << "}\n";
  }
}

void WriteAnalyses(std::ostream& out, const std::optional<FlutterSpec>& flutter,
                   const std::vector<SimulationSpec>& simulations) {
  if (!flutter && simulations.empty()) return;
  out << "analyses:\n";
  if (flutter) {
    out << "  flutter:\n";
    out << "    density: " << Number(flutter->density) << "\n";
    out << "    velocities: " << Numbers(flutter->velocities, 6) << "\n";
    out << "    pk: " << (flutter->pk ? "true" : "false") << "\n";
    out << "    speed_tolerance: " << Number(flutter->speed_tolerance) << "\n";
  }
  if (simulations.empty()) return;
  out << "  simulations:\n";
  for (const SimulationSpec& simulation : simulations) WriteSimulation(out, simulation);
}

void WriteOutputs(std::ostream& out, const OutputSpec& outputs) {
  if (outputs.hdf5.empty() && outputs.json.empty()) return;
  out << "outputs:\n";
  if (!outputs.hdf5.empty()) out << "  hdf5: " << Quote(outputs.hdf5) << "\n";
  if (!outputs.json.empty()) out << "  json: " << Quote(outputs.json) << "\n";
}

}  // namespace

void WriteDeck(const std::string& path, const AeroelasticPlant& plant,
               const std::vector<FitSpec>& fits, const std::optional<FlutterSpec>& flutter,
               const std::vector<SimulationSpec>& simulations, const OutputSpec& outputs) {
  std::ostringstream yaml;
  yaml << "# adam model deck (docs/input-format.md), written by adam " << ADAM_VERSION << "\n";
  yaml << "adam_deck: 1\n";
  yaml << "name: " << Quote(plant.name) << "\n";
  WriteUnits(yaml, plant.units);
  WriteStructure(yaml, plant.structure);
  WriteAerodynamics(yaml, plant, fs::path(path));
  WriteFits(yaml, fits, plant.tables);
  WriteAnalyses(yaml, flutter, simulations);
  WriteOutputs(yaml, outputs);

  std::ofstream file(path);
  file << yaml.str();
  file.close();
  if (!file) throw std::runtime_error("cannot write the deck '" + path + "'");
}

void WriteDeck(const std::string& path, const Deck& deck) {
  WriteDeck(path, deck.plant, deck.fits, deck.flutter, deck.simulations, deck.outputs);
}

}  // namespace adam
