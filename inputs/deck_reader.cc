// Reads a model deck (docs/input-format.md). Each section has its own reader; all of them
// report through YamlEntry, so every message starts with file:line:col and names the key.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "inputs/deck.h"
#include "inputs/deck_units.h"
#include "inputs/input_error.h"
#include "inputs/matrix_source.h"
#include "inputs/yaml_entry.h"

namespace adam {
namespace {

namespace fs = std::filesystem;

constexpr int kDeckVersion = 1;
// Pade fits with more than 15 coefficients per element are ill-conditioned (ADAM, Eq. 3-4).
constexpr int kMaxPadeCoefficients = 15;
// Two reduced frequencies (or Mach numbers) typed in two places, e.g. the deck and a CSV
// file, name the same point when they agree to round-off.
constexpr double kSameValueTolerance = 1e-12;

std::string Join(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) joined += (joined.empty() ? "" : ", ") + name;
  return joined;
}

std::string Number(double value) { return FormatRoundTrip(value); }

std::string Shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

bool SameValue(double a, double b) {
  return std::abs(a - b) <= kSameValueTolerance * std::max({1.0, std::abs(a), std::abs(b)});
}

std::string DidYouMean(const std::string& name, const std::vector<std::string>& allowed) {
  const std::string suggestion = SuggestName(name, allowed);
  return suggestion.empty() ? "" : "; did you mean '" + suggestion + "'?";
}

// Fails unless `name` is one of `allowed`.
void CheckOneOf(const YamlEntry& entry, const std::string& name,
                const std::vector<std::string>& allowed) {
  if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) return;
  entry.Fail(entry.key() + " must be one of " + Join(allowed) + "; found '" + name + "'" +
             DidYouMean(name, allowed));
}

double ReadNonNegative(const YamlEntry& entry) {
  const double value = entry.AsDouble();
  if (value < 0.0) entry.FailExpected(">= 0");
  return value;
}

// A non-empty list of distinct names.
std::vector<std::string> ReadNames(const YamlEntry& entry) {
  std::vector<std::string> names;
  for (const YamlEntry& item : entry.AsSequence()) {
    const std::string name = item.AsString();
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      item.Fail(item.key() + " repeats the name '" + name + "'");
    }
    names.push_back(name);
  }
  if (names.empty()) entry.FailExpected("a non-empty list of names");
  return names;
}

// --- matrices ---------------------------------------------------------------------------------

class MatrixReader {
 public:
  explicit MatrixReader(fs::path folder) : folder_(std::move(folder)) {}

  // A matrix given inline ([[a, b], [c, d]]), as {diagonal: [...]}, {csv: file} or
  // {hdf5: "file.h5:/dataset"}, checked to be rows x cols and finite.
  Eigen::MatrixXd Read(const YamlEntry& entry, Eigen::Index rows, Eigen::Index cols,
                       const std::string& meaning) const {
    std::string source;
    const Eigen::MatrixXd matrix = ReadAnyShape(entry, &source);
    if (matrix.rows() != rows || matrix.cols() != cols) {
      entry.Fail(entry.key() + " must be " + Shape(rows, cols) + " (" + meaning + "); found " +
                 Shape(matrix.rows(), matrix.cols()) + source);
    }
    return matrix;
  }

  // The aerodynamic table given as {csv: file}, {hdf5: "file.h5:/group"} or inline
  // [{k: 0, re: [[...]], im: [[...]]}, ...]; `source` tells where it came from.
  AeroTable ReadTable(const YamlEntry& entry, Eigen::Index rows, Eigen::Index cols,
                      const std::string& meaning, std::string* source) const {
    if (entry.node().IsSequence()) {
      source->clear();
      return ReadInlineTable(entry, rows, cols, meaning);
    }
    const YamlMap map = entry.AsMap({"csv", "hdf5"});
    if (std::optional<YamlEntry> csv = map.Optional("csv")) {
      const std::string path = Resolve(csv->AsString());
      *source = " in '" + path + "'";
      return ReadCsvAeroTable(path, static_cast<int>(rows), static_cast<int>(cols), Origin(*csv, entry));
    }
    if (std::optional<YamlEntry> hdf5 = map.Optional("hdf5")) {
      const Hdf5Reference reference = ReadHdf5Reference(*hdf5);
      *source = " in '" + reference.file + ":" + reference.object + "'";
      AeroTable table = ReadHdf5AeroTable(reference.file, reference.object, Origin(*hdf5, entry));
      if (table.num_rows() != rows || table.num_columns() != cols) {
        entry.Fail(entry.key() + " must be " + Shape(rows, cols) + " (" + meaning + "); found " +
                   Shape(table.num_rows(), table.num_columns()) + *source);
      }
      if (table.matrices.empty()) entry.Fail(entry.key() + *source + " holds no reduced frequency");
      return table;
    }
    entry.FailExpected("a list [{k, re, im}, ...], {csv: file} or {hdf5: \"file.h5:/group\"}");
  }

 private:
  Eigen::MatrixXd ReadAnyShape(const YamlEntry& entry, std::string* source) const {
    if (entry.node().IsSequence()) return ReadInline(entry);
    if (!entry.node().IsMap()) {
      entry.FailExpected(
          "a matrix: [[row], ...], {diagonal: [...]}, {csv: file} or {hdf5: \"file.h5:/dataset\"}");
    }
    const YamlMap map = entry.AsMap({"csv", "hdf5", "diagonal"});
    if (entry.node().size() != 1) {
      entry.Fail(entry.key() + " must have exactly one of csv, hdf5, diagonal; found " +
                 std::to_string(entry.node().size()) + " keys");
    }
    if (std::optional<YamlEntry> diagonal = map.Optional("diagonal")) {
      const std::vector<double> values = diagonal->AsDoubles();
      return Eigen::Map<const Eigen::VectorXd>(values.data(), values.size()).asDiagonal();
    }
    Eigen::MatrixXd matrix;
    if (std::optional<YamlEntry> csv = map.Optional("csv")) {
      const std::string path = Resolve(csv->AsString());
      *source = " in '" + path + "'";
      matrix = ReadCsvMatrix(path, Origin(*csv, entry));
    } else {
      const YamlEntry hdf5 = map.Required("hdf5");
      const Hdf5Reference reference = ReadHdf5Reference(hdf5);
      *source = " in '" + reference.file + ":" + reference.object + "'";
      matrix = ReadHdf5Matrix(reference.file, reference.object, Origin(hdf5, entry));
    }
    return matrix;
  }

  static Eigen::MatrixXd ReadInline(const YamlEntry& entry) {
    const std::vector<YamlEntry> rows = entry.AsSequence();
    std::vector<std::vector<double>> values;
    for (const YamlEntry& row : rows) {
      if (!row.node().IsSequence()) row.FailExpected("a matrix row [a, b, ...]");
      values.push_back(row.AsDoubles());
      if (values.back().size() != values.front().size()) {
        row.Fail(row.key() + " has " + std::to_string(values.back().size()) + " values; " +
                 rows.front().key() + " has " + std::to_string(values.front().size()));
      }
    }
    Eigen::MatrixXd matrix(values.size(), values.empty() ? 0 : values.front().size());
    for (size_t i = 0; i < values.size(); ++i) {
      for (size_t j = 0; j < values[i].size(); ++j) matrix(i, j) = values[i][j];
    }
    return matrix;
  }

  AeroTable ReadInlineTable(const YamlEntry& entry, Eigen::Index rows, Eigen::Index cols,
                            const std::string& meaning) const {
    AeroTable table;
    for (const YamlEntry& item : entry.AsSequence()) {
      const YamlMap map = item.AsMap({"k", "re", "im"});
      const YamlEntry k = map.Required("k");
      const double value = ReadNonNegative(k);
      if (!table.reduced_frequencies.empty() && value <= table.reduced_frequencies.back()) {
        k.Fail(k.key() + " = " + Number(value) + " must be greater than the previous k = " +
               Number(table.reduced_frequencies.back()) + " (strictly increasing)");
      }
      table.reduced_frequencies.push_back(value);
      Eigen::MatrixXcd q(rows, cols);
      q.real() = Read(map.Required("re"), rows, cols, meaning);
      q.imag() = Read(map.Required("im"), rows, cols, meaning);
      table.matrices.push_back(q);
    }
    if (table.matrices.empty()) entry.FailExpected("a non-empty list of {k, re, im}");
    return table;
  }

  Hdf5Reference ReadHdf5Reference(const YamlEntry& entry) const {
    Hdf5Reference reference;
    if (!ParseHdf5Reference(entry.AsString(), &reference)) {
      entry.FailExpected("\"file.h5:/path/in/file\"");
    }
    reference.file = Resolve(reference.file);
    return reference;
  }

  std::string Resolve(const std::string& relative) const {
    const fs::path path(relative);
    return (path.is_absolute() ? path : folder_ / path).lexically_normal().string();
  }

  // Messages about a file point at its reference and name the matrix's key.
  static SourceOrigin Origin(const YamlEntry& reference, const YamlEntry& matrix) {
    return {reference.Position(), matrix.key()};
  }

  fs::path folder_;
};

// --- sections -------------------------------------------------------------------------------

UnitSystem ReadUnits(const YamlEntry& entry) {
  std::vector<std::string> names;
  for (const UnitSystem& system : NamedUnitSystems()) names.push_back(system.name);
  if (entry.node().IsScalar()) {
    const std::string name = entry.AsString();
    for (const UnitSystem& system : NamedUnitSystems()) {
      if (system.name == name) return system;
    }
    entry.Fail("units must be one of " + Join(names) +
               " or a map {length, mass, time, force}; found '" + name + "'" +
               DidYouMean(name, names));
  }
  const YamlMap map = entry.AsMap({"name", "length", "mass", "time", "force"});
  UnitSystem units;
  const auto read_unit = [&map](const std::string& quantity) {
    const YamlEntry unit = map.Required(quantity);
    const std::string name = unit.AsString();
    CheckOneOf(unit, name, KnownUnits(quantity));
    return name;
  };
  units.length = read_unit("length");
  units.mass = read_unit("mass");
  units.time = read_unit("time");
  units.force = read_unit("force");
  const std::string inconsistency = DescribeInconsistentUnits(units);
  if (!inconsistency.empty()) entry.Fail("units are not consistent: " + inconsistency);
  const std::optional<YamlEntry> name = map.Optional("name");
  units.name = name ? name->AsString() : units.length + "-" + units.mass + "-" + units.time;
  return units;
}

ModalStructure ReadStructure(const YamlMap& map, const MatrixReader& matrices) {
  ModalStructure structure;
  structure.coordinates = ReadNames(map.Required("coordinates"));
  const Eigen::Index n_s = structure.num_structural();
  if (std::optional<YamlEntry> units = map.Optional("coordinate_units")) {
    for (const YamlEntry& unit : units->AsSequence()) {
      structure.coordinate_units.push_back(unit.AsString());
    }
    if (static_cast<Eigen::Index>(structure.coordinate_units.size()) != n_s) {
      units->Fail("structure.coordinate_units must have one unit per coordinate (" +
                  std::to_string(n_s) + "); found " +
                  std::to_string(structure.coordinate_units.size()));
    }
  }
  if (std::optional<YamlEntry> controls = map.Optional("control_surfaces")) {
    structure.control_surfaces = ReadNames(*controls);
    for (size_t i = 0; i < structure.control_surfaces.size(); ++i) {
      const std::string& name = structure.control_surfaces[i];
      if (std::find(structure.coordinates.begin(), structure.coordinates.end(), name) !=
          structure.coordinates.end()) {
        controls->AsSequence()[i].Fail(controls->key() + "[" + std::to_string(i) + "] '" + name +
                                       "' is already a structural coordinate");
      }
    }
  }
  const Eigen::Index n_c = structure.num_controls();

  const auto read_square = [&](const std::string& key) {
    return matrices.Read(map.Required(key), n_s, n_s, "one row and column per coordinate");
  };
  const auto check = [&map](const std::string& key, const std::string& problem) {
    if (!problem.empty()) map.Required(key).Fail("structure." + key + ": " + problem);
  };
  structure.mass = read_square("mass");
  check("mass", DescribeNotSymmetric(structure.mass));
  check("mass", DescribeNotPositiveDefinite(structure.mass));
  structure.stiffness = read_square("stiffness");
  check("stiffness", DescribeNotSymmetric(structure.stiffness));
  structure.damping = map.Has("damping") ? read_square("damping")
                                         : Eigen::MatrixXd::Zero(n_s, n_s).eval();

  if (std::optional<YamlEntry> g = map.Optional("structural_damping")) {
    const std::vector<YamlEntry> items = g->AsSequence();
    if (static_cast<Eigen::Index>(items.size()) != n_s) {
      g->Fail(g->key() + " must have " + std::to_string(n_s) +
              " values (one per coordinate); found " + std::to_string(items.size()));
    }
    structure.structural_damping.resize(n_s);
    for (Eigen::Index i = 0; i < n_s; ++i) structure.structural_damping(i) = ReadNonNegative(items[i]);
  }

  const auto read_coupling = [&](const std::string& key) -> Eigen::MatrixXd {
    const std::optional<YamlEntry> entry = map.Optional(key);
    if (!entry) return Eigen::MatrixXd::Zero(n_s, n_c);
    if (n_c == 0) entry->Fail("structure." + key + " needs structure.control_surfaces");
    return matrices.Read(*entry, n_s, n_c, "one row per coordinate, one column per control surface");
  };
  structure.mass_sc = read_coupling("mass_sc");
  structure.damping_sc = read_coupling("damping_sc");
  structure.stiffness_sc = read_coupling("stiffness_sc");
  return structure;
}

// The deck's list of reduced frequencies: >= 0, strictly increasing.
std::vector<double> ReadReducedFrequencies(const YamlEntry& entry) {
  std::vector<double> k;
  for (const YamlEntry& item : entry.AsSequence()) {
    const double value = ReadNonNegative(item);
    if (!k.empty() && value == k.back()) {
      item.Fail(item.key() + " = " + Number(value) + " is duplicated (reduced frequencies must be strictly increasing)");
    }
    if (!k.empty() && value < k.back()) {
      item.Fail(item.key() + " = " + Number(value) + " must be greater than the previous value " +
                Number(k.back()) + " (reduced frequencies must be strictly increasing)");
    }
    k.push_back(value);
  }
  if (k.empty()) entry.FailExpected("a non-empty list of reduced frequencies");
  return k;
}

// Reduced frequencies that came from a file rather than the deck (HDF5 may hold any order).
void CheckFileReducedFrequencies(const YamlEntry& q, const std::string& source,
                                 const std::vector<double>& k) {
  for (size_t n = 0; n < k.size(); ++n) {
    if (k[n] < 0.0 || (n > 0 && k[n] <= k[n - 1])) {
      q.Fail(q.key() + source + ": reduced frequency " + std::to_string(n) + " = " + Number(k[n]) +
             " must be >= 0 and greater than the previous one (strictly increasing)");
    }
  }
}

AeroTable ReadAeroTable(const YamlMap& map, const ModalStructure& structure,
                         const MatrixReader& matrices) {
  const Eigen::Index rows = structure.num_structural();
  const Eigen::Index cols = rows + structure.num_controls();
  const YamlEntry q = map.Required("Q");
  std::string source;
  AeroTable table = matrices.ReadTable(
      q, rows, cols, "one row per coordinate; one column per coordinate, then per control surface",
      &source);
  table.mach = ReadNonNegative(map.Required("mach"));
  CheckFileReducedFrequencies(q, source, table.reduced_frequencies);

  const std::optional<YamlEntry> listed = map.Optional("reduced_frequencies");
  if (!listed) {
    if (table.reduced_frequencies.empty()) {
      map.entry().Fail("missing required key " + map.entry().key() +
                       ".reduced_frequencies: the HDF5 group" + source +
                       " has no reduced_frequencies dataset");
    }
    return table;
  }
  const std::vector<double> k = ReadReducedFrequencies(*listed);
  if (table.reduced_frequencies.empty()) {
    if (k.size() != table.matrices.size()) {
      listed->Fail(listed->key() + " lists " + std::to_string(k.size()) +
                   " reduced frequencies but Q" + source + " holds " +
                   std::to_string(table.matrices.size()) + " matrices");
    }
  } else {
    for (size_t n = 0; n < std::max(k.size(), table.reduced_frequencies.size()); ++n) {
      const bool both = n < k.size() && n < table.reduced_frequencies.size();
      if (both && SameValue(k[n], table.reduced_frequencies[n])) continue;
      listed->Fail(listed->key() + " does not match the k of Q" + source + ": entry " +
                   std::to_string(n) + " is " +
                   (n < k.size() ? Number(k[n]) : std::string("missing")) + " in the deck and " +
                   (n < table.reduced_frequencies.size() ? Number(table.reduced_frequencies[n])
                                                          : std::string("missing")) +
                   " in Q");
    }
  }
  table.reduced_frequencies = k;
  return table;
}

void ReadAerodynamics(const YamlMap& map, const MatrixReader& matrices, AeroelasticPlant* plant) {
  plant->reference.semichord = map.Required("semichord").AsPositiveDouble();
  plant->reference.reference_area = map.Required("reference_area").AsPositiveDouble();
  const YamlEntry tables = map.Required("tables");
  for (const YamlEntry& item : tables.AsSequence()) {
    AeroTable table = ReadAeroTable(item.AsMap({"mach", "reduced_frequencies", "Q"}),
                                plant->structure, matrices);
    if (!plant->tables.empty() && table.mach <= plant->tables.back().mach) {
      item.Fail(item.key() + ".mach = " + Number(table.mach) +
                " must be greater than the previous table's mach " +
                Number(plant->tables.back().mach) + " (tables sorted by Mach, no repeats)");
    }
    plant->tables.push_back(std::move(table));
  }
  if (plant->tables.empty()) tables.FailExpected("a non-empty list of tables");
}

int ReadFitTable(const YamlMap& map, const std::vector<AeroTable>& tables) {
  const std::optional<YamlEntry> mach = map.Optional("mach");
  if (!mach) return 0;
  const double value = mach->AsDouble();
  std::string available;
  for (size_t i = 0; i < tables.size(); ++i) {
    if (SameValue(tables[i].mach, value)) return static_cast<int>(i);
    available += (i ? ", " : "") + Number(tables[i].mach);
  }
  mach->Fail(mach->key() + " = " + Number(value) + " matches no table; aerodynamics.tables have mach " +
             available);
}

int CountInRange(const std::vector<double>& k, double lo, double hi) {
  return static_cast<int>(std::count_if(k.begin(), k.end(),
                                        [&](double value) { return value >= lo && value <= hi; }));
}

void ReadRoger(const YamlMap& map, const AeroTable& table, const std::string& table_key,
               FitSpec* fit) {
  const YamlEntry lags = map.Required("lags");
  for (const YamlEntry& item : lags.AsSequence()) {
    const double lag = item.AsPositiveDouble();
    if (std::find(fit->lags.begin(), fit->lags.end(), lag) != fit->lags.end()) {
      item.Fail(item.key() + " = " + Number(lag) + " repeats a lag (lags must be distinct)");
    }
    fit->lags.push_back(lag);
  }
  if (fit->lags.empty()) lags.FailExpected("a non-empty list of lags");
  const std::string what = map.entry().key() + " (roger)";
  if (table.reduced_frequencies.front() != 0.0) {
    map.entry().Fail(what + " needs Q at k = 0; " + table_key + " starts at k = " +
                     Number(table.reduced_frequencies.front()));
  }
  // A0 = Q(0); A1, A2 and one matrix per lag from the real and imaginary parts at k > 0.
  const int unknowns = static_cast<int>(fit->lags.size()) + 2;
  const int equations = 2 * (table.num_frequencies() - 1);
  if (equations < unknowns) {
    map.entry().Fail(what + " with " + std::to_string(fit->lags.size()) + " lags needs at least " +
                     std::to_string((unknowns + 1) / 2) + " reduced frequencies above k = 0; " +
                     table_key + " has " + std::to_string(table.num_frequencies() - 1));
  }
}

void ReadPade(const YamlMap& map, const AeroTable& table, FitSpec* fit) {
  const auto read_order = [&map](const std::string& key, int minimum, int fallback) {
    const std::optional<YamlEntry> entry = map.Optional(key);
    if (!entry) return fallback;
    const int value = entry->AsInt();
    if (value < minimum) entry->FailExpected("an integer >= " + std::to_string(minimum));
    return value;
  };
  fit->numerator_order = read_order("numerator_order", 0, fit->numerator_order);
  fit->denominator_order = read_order("denominator_order", 1, fit->denominator_order);
  fit->iterations = read_order("iterations", 0, fit->iterations);
  const int coefficients = fit->numerator_order + fit->denominator_order + 1;
  if (coefficients > kMaxPadeCoefficients) {
    map.entry().Fail(map.entry().key() + " (pade) has n + d + 1 = " + std::to_string(coefficients) +
                     " coefficients per element (n = " + std::to_string(fit->numerator_order) +
                     ", d = " + std::to_string(fit->denominator_order) + "); at most " +
                     std::to_string(kMaxPadeCoefficients) + " are allowed");
  }
  // Each tabulated k gives two real equations (real and imaginary part) per element.
  const auto check_points = [&](const YamlEntry& where, const std::string& range, int count) {
    if (2 * count >= coefficients) return;
    where.Fail(where.key() + " (pade N" + std::to_string(fit->numerator_order) + "/D" +
               std::to_string(fit->denominator_order) + ") needs at least " +
               std::to_string((coefficients + 1) / 2) + " tabulated reduced frequencies" + range +
               "; found " + std::to_string(count));
  };
  const std::optional<YamlEntry> ranges = map.Optional("k_ranges");
  if (!ranges) {
    check_points(map.entry(), "", table.num_frequencies());
    return;
  }
  for (const YamlEntry& item : ranges->AsSequence()) {
    const std::vector<double> bounds = item.AsDoubles();
    if (bounds.size() != 2) item.FailExpected("a pair [k_lo, k_hi]");
    const auto [lo, hi] = std::make_pair(bounds[0], bounds[1]);
    if (lo < 0.0 || hi <= lo) {
      item.Fail(item.key() + " = [" + Number(lo) + ", " + Number(hi) +
                "] must have 0 <= k_lo < k_hi");
    }
    if (!fit->k_ranges.empty() && lo < fit->k_ranges.back().second) {
      item.Fail(item.key() + " starts at " + Number(lo) + ", inside the previous range ending at " +
                Number(fit->k_ranges.back().second) + " (ranges must be increasing, not overlapping)");
    }
    check_points(item, " in [" + Number(lo) + ", " + Number(hi) + "]",
                 CountInRange(table.reduced_frequencies, lo, hi));
    fit->k_ranges.emplace_back(lo, hi);
  }
  if (fit->k_ranges.empty()) ranges->FailExpected("a non-empty list of [k_lo, k_hi] pairs");
}

std::vector<FitSpec> ReadFits(const YamlEntry& entry, const std::vector<AeroTable>& tables) {
  const std::vector<std::string> kRoger = {"name", "kind", "mach", "lags"};
  const std::vector<std::string> kPade = {"name", "kind", "mach", "numerator_order",
                                          "denominator_order", "iterations", "k_ranges"};
  std::vector<std::string> all = kPade;
  all.push_back("lags");
  std::vector<FitSpec> fits;
  std::vector<std::string> names;
  for (const YamlEntry& item : entry.AsSequence()) {
    const YamlEntry kind = YamlMap(item, all).Required("kind");
    FitSpec fit;
    fit.kind = kind.AsString();
    CheckOneOf(kind, fit.kind, {"roger", "pade"});
    // Keys of the other kind would be silently ignored, so they are errors here.
    const YamlMap map(item, fit.kind == "roger" ? kRoger : kPade);
    const std::optional<YamlEntry> name = map.Optional("name");
    fit.name = name ? name->AsString() : fit.kind;
    const auto earlier = std::find(names.begin(), names.end(), fit.name);
    if (earlier != names.end()) {
      (name ? *name : item).Fail(item.key() + ".name '" + fit.name + "' is already used by " +
                                 entry.key() + "[" + std::to_string(earlier - names.begin()) +
                                 "]; give each fit its own name");
    }
    fit.mach_index = ReadFitTable(map, tables);
    const AeroTable& table = tables[fit.mach_index];
    const std::string table_key = "aerodynamics.tables[" + std::to_string(fit.mach_index) + "]";
    if (fit.kind == "roger") {
      ReadRoger(map, table, table_key, &fit);
    } else {
      ReadPade(map, table, &fit);
    }
    names.push_back(fit.name);
    fits.push_back(std::move(fit));
  }
  return fits;
}

std::vector<double> ReadVelocities(const YamlEntry& entry) {
  if (entry.node().IsMap()) {
    const YamlMap map = entry.AsMap({"from", "to", "count"});
    const double from = map.Required("from").AsPositiveDouble();
    const YamlEntry to_entry = map.Required("to");
    const double to = to_entry.AsDouble();
    if (to <= from) to_entry.FailExpected("greater than from = " + Number(from));
    const YamlEntry count_entry = map.Required("count");
    const int count = count_entry.AsInt();
    if (count < 2) count_entry.FailExpected("an integer >= 2");
    std::vector<double> velocities(count);
    for (int i = 0; i < count; ++i) velocities[i] = from + (to - from) * i / (count - 1);
    velocities.back() = to;
    return velocities;
  }
  if (!entry.node().IsSequence()) {
    entry.FailExpected("a list of speeds or {from, to, count}");
  }
  std::vector<double> velocities;
  for (const YamlEntry& item : entry.AsSequence()) {
    const double v = item.AsPositiveDouble();
    if (!velocities.empty() && v <= velocities.back()) {
      item.Fail(item.key() + " = " + Number(v) + " must be greater than the previous speed " +
                Number(velocities.back()) + " (speeds strictly increasing)");
    }
    velocities.push_back(v);
  }
  if (velocities.size() < 2) entry.FailExpected("a list of at least 2 speeds");
  return velocities;
}

FlutterSpec ReadFlutter(const YamlMap& map) {
  FlutterSpec flutter;
  flutter.density = map.Required("density").AsPositiveDouble();
  flutter.velocities = ReadVelocities(map.Required("velocities"));
  if (std::optional<YamlEntry> pk = map.Optional("pk")) flutter.pk = pk->AsBool();
  if (std::optional<YamlEntry> tolerance = map.Optional("speed_tolerance")) {
    flutter.speed_tolerance = tolerance->AsPositiveDouble();
    if (flutter.speed_tolerance >= 1.0) tolerance->FailExpected("a relative tolerance < 1");
  }
  return flutter;
}

std::vector<InitialCondition> ReadInitialConditions(const YamlEntry& entry,
                                                    const ModalStructure& structure) {
  std::vector<InitialCondition> conditions;
  for (const YamlEntry& item : entry.AsSequence()) {
    const YamlMap map = item.AsMap({"coordinate", "displacement", "velocity"});
    InitialCondition condition;
    const YamlEntry coordinate = map.Required("coordinate");
    condition.coordinate = coordinate.AsString();
    CheckOneOf(coordinate, condition.coordinate, structure.coordinates);
    for (const InitialCondition& earlier : conditions) {
      if (earlier.coordinate == condition.coordinate) {
        coordinate.Fail(coordinate.key() + " '" + condition.coordinate +
                        "' already has an initial condition in " + entry.key());
      }
    }
    if (std::optional<YamlEntry> x = map.Optional("displacement")) condition.displacement = x->AsDouble();
    if (std::optional<YamlEntry> v = map.Optional("velocity")) condition.velocity = v->AsDouble();
    conditions.push_back(condition);
  }
  return conditions;
}

SimulationSpec ReadSimulation(const YamlMap& map, const std::vector<FitSpec>& fits,
                              const std::optional<FlutterSpec>& flutter,
                              const ModalStructure& structure) {
  SimulationSpec simulation;
  const std::string& key = map.entry().key();
  const YamlEntry name = map.Required("name");
  simulation.name = name.AsString();
  if (simulation.name.find('/') != std::string::npos || simulation.name == "." ||
      simulation.name == "..") {
    name.FailExpected("a name usable as an HDF5 group (no '/')");
  }
  const YamlEntry fit = map.Required("fit");
  simulation.fit = fit.AsString();
  std::vector<std::string> fit_names;
  for (const FitSpec& spec : fits) fit_names.push_back(spec.name);
  if (std::find(fit_names.begin(), fit_names.end(), simulation.fit) == fit_names.end()) {
    fit.Fail(fit.key() + " '" + simulation.fit + "' names no fit" +
             DidYouMean(simulation.fit, fit_names) + " (fits: " +
             (fit_names.empty() ? std::string("none") : Join(fit_names)) + ")");
  }

  const std::optional<YamlEntry> velocity = map.Optional("velocity");
  const std::optional<YamlEntry> fraction = map.Optional("flutter_fraction");
  if (velocity.has_value() == fraction.has_value()) {
    map.entry().Fail(key + " needs exactly one of velocity or flutter_fraction; found " +
                     (velocity ? "both" : "neither"));
  }
  if (velocity) simulation.velocity = velocity->AsPositiveDouble();
  if (fraction) {
    simulation.flutter_fraction = fraction->AsPositiveDouble();
    if (!flutter) {
      fraction->Fail(fraction->key() +
                     " needs analyses.flutter (the flutter speed comes from its speed sweep)");
    }
  }
  if (std::optional<YamlEntry> density = map.Optional("density")) {
    simulation.density = density->AsPositiveDouble();
  } else if (flutter) {
    simulation.density = flutter->density;
  } else {
    map.entry().Fail("missing required key " + key +
                     ".density (there is no analyses.flutter.density to default to)");
  }
  if (std::optional<YamlEntry> duration = map.Optional("duration")) {
    simulation.duration = duration->AsPositiveDouble();
  }
  if (std::optional<YamlEntry> step = map.Optional("output_step")) {
    simulation.output_step = step->AsPositiveDouble();
    if (simulation.output_step > simulation.duration) {
      step->FailExpected("at most the duration " + Number(simulation.duration));
    }
  }
  if (std::optional<YamlEntry> rtol = map.Optional("rtol")) {
    simulation.rtol = rtol->AsPositiveDouble();
    if (simulation.rtol >= 1.0) rtol->FailExpected("a relative tolerance < 1");
  }
  if (std::optional<YamlEntry> atol = map.Optional("atol")) simulation.atol = atol->AsPositiveDouble();
  if (std::optional<YamlEntry> solver = map.Optional("linear_solver")) {
    simulation.linear_solver = solver->AsString();
    CheckOneOf(*solver, simulation.linear_solver, {"auto", "dense", "klu", "modal"});
  }
  if (std::optional<YamlEntry> conditions = map.Optional("initial_conditions")) {
    simulation.initial_conditions = ReadInitialConditions(*conditions, structure);
  }
  return simulation;
}

void ReadAnalyses(const YamlMap& map, const ModalStructure& structure, Deck* deck) {
  if (std::optional<YamlEntry> flutter = map.Optional("flutter")) {
    deck->flutter = ReadFlutter(flutter->AsMap({"density", "velocities", "pk", "speed_tolerance"}));
  }
  const std::optional<YamlEntry> simulations = map.Optional("simulations");
  if (!simulations) return;
  for (const YamlEntry& item : simulations->AsSequence()) {
    const YamlMap simulation = item.AsMap({"name", "fit", "velocity", "flutter_fraction", "density",
                                           "duration", "output_step", "rtol", "atol",
                                           "linear_solver", "initial_conditions"});
    deck->simulations.push_back(ReadSimulation(simulation, deck->fits, deck->flutter, structure));
    for (size_t i = 0; i + 1 < deck->simulations.size(); ++i) {
      if (deck->simulations[i].name != deck->simulations.back().name) continue;
      simulation.Required("name").Fail(item.key() + ".name '" + deck->simulations.back().name +
                                       "' is already used by " + simulations->key() + "[" +
                                       std::to_string(i) + "]");
    }
  }
}

OutputSpec ReadOutputs(const YamlMap& map) {
  OutputSpec outputs;
  if (std::optional<YamlEntry> hdf5 = map.Optional("hdf5")) outputs.hdf5 = hdf5->AsString();
  if (std::optional<YamlEntry> json = map.Optional("json")) outputs.json = json->AsString();
  return outputs;
}

void CheckVersion(const YamlEntry& root) {
  const YamlEntry version(root.file(), root.node()["adam_deck"], "adam_deck");
  if (!version.node().IsDefined()) {
    root.Fail("missing required key adam_deck (this adam reads adam_deck: " +
              std::to_string(kDeckVersion) + ")");
  }
  const int number = version.AsInt();
  if (number != kDeckVersion) {
    version.Fail("unsupported adam_deck version " + std::to_string(number) +
                 "; this adam reads version " + std::to_string(kDeckVersion));
  }
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path + ": cannot open the deck file" +
                     (fs::exists(path) ? "" : std::string(" (no such file)")));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

YAML::Node ParseYaml(const std::string& path, const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    throw InputError(path + ":" + std::to_string(error.mark.line + 1) + ":" +
                     std::to_string(error.mark.column + 1) + ": YAML syntax error: " + error.msg);
  }
}

}  // namespace

Deck ReadDeck(const std::string& path) {
  Deck deck;
  deck.path = path;
  deck.text = ReadWholeFile(path);
  const std::vector<std::string> kTopLevel = {"adam_deck", "name",     "units",   "structure",
                                              "aerodynamics", "fits", "analyses", "outputs"};
  const YamlEntry root(path, ParseYaml(path, deck.text), "");
  if (!root.node().IsMap()) root.FailExpected("a map with keys " + Join(kTopLevel));
  CheckVersion(root);
  const YamlMap top = root.AsMap(kTopLevel);
  const MatrixReader matrices(fs::path(path).parent_path());

  AeroelasticPlant& plant = deck.plant;
  const std::optional<YamlEntry> name = top.Optional("name");
  plant.name = name ? name->AsString() : fs::path(path).stem().string();
  plant.units = ReadUnits(top.Required("units"));
  plant.structure = ReadStructure(
      top.Required("structure")
          .AsMap({"coordinates", "coordinate_units", "mass", "stiffness", "damping", "structural_damping",
                  "control_surfaces", "mass_sc", "damping_sc", "stiffness_sc"}),
      matrices);
  ReadAerodynamics(top.Required("aerodynamics").AsMap({"semichord", "reference_area", "tables"}),
                   matrices, &plant);
  if (std::optional<YamlEntry> fits = top.Optional("fits")) deck.fits = ReadFits(*fits, plant.tables);
  if (std::optional<YamlEntry> analyses = top.Optional("analyses")) {
    ReadAnalyses(analyses->AsMap({"flutter", "simulations"}), plant.structure, &deck);
  }
  if (std::optional<YamlEntry> outputs = top.Optional("outputs")) {
    deck.outputs = ReadOutputs(outputs->AsMap({"hdf5", "json"}));
  }
  return deck;
}

}  // namespace adam
