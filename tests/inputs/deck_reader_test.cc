// ReadDeck (inputs/deck.h): a valid deck in every matrix form, and one test per class of
// user error, each checking file:line:col, the key path and what was expected and found.
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "inputs/deck.h"
#include "inputs/input_error.h"
#include "inputs/matrix_source.h"
#include "models/typical_section.h"

namespace adam {
namespace {

namespace fs = std::filesystem;

// Passes when `part` occurs in `text`; on failure shows both.
::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "'\n  does not contain\n'" << part << "'";
}

// The values a test CSV or HDF5 table holds at (k, i, j), 1-based; chosen so that a swapped
// index or frequency changes the value.
double TableRe(double k, int i, int j) { return k + 10.0 * i + 0.1 * j; }
double TableIm(double k, int i, int j) { return -k * (i + 2.0 * j); }

std::string GafCsv(const std::vector<double>& reduced_frequencies, int rows, int cols) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "# test table\nk,i,j,re,im\n";
  // Written from the highest k down: the reader must not depend on the line order.
  for (auto k = reduced_frequencies.rbegin(); k != reduced_frequencies.rend(); ++k) {
    for (int i = 1; i <= rows; ++i) {
      for (int j = 1; j <= cols; ++j) {
        csv << *k << ", " << i << ", " << j << ", " << TableRe(*k, i, j) << ", "
            << TableIm(*k, i, j) << "\n";
      }
    }
  }
  return csv.str();
}

// Line numbers matter: the error tests below point at them.
const char kValidDeck[] = R"(adam_deck: 1
name: test section
units: SI
structure:
  coordinates: [h/b, alpha]
  mass: [[1.0, 0.1], [0.1, 0.24]]
  stiffness: [[0.16, 0.0], [0.0, 0.24]]
aerodynamics:
  semichord: 1.0
  reference_area: 1.0
  tables:
    - mach: 0.0
      reduced_frequencies: [0.0, 0.5, 1.0]
      Q: {csv: gaf.csv}
fits:
  - {name: roger, kind: roger, lags: [0.2]}
  - {name: pade, kind: pade, numerator_order: 2, denominator_order: 1}
analyses:
  flutter: {density: 1.225, velocities: {from: 10, to: 400, count: 40}}
  simulations:
    - {name: below, fit: pade, flutter_fraction: 0.9, duration: 0.5, output_step: 0.001, initial_conditions: [{coordinate: alpha, displacement: 0.01}]}
outputs: {hdf5: out.h5}
)";

class DeckReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() / ("adam_deck_reader_" + test + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    WriteFile("gaf.csv", GafCsv({0.0, 0.5, 1.0}, 2, 2));
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteFile(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  std::string DeckPath() const { return (dir_ / "deck.yaml").string(); }

  Deck Read(const std::string& text) const {
    WriteFile("deck.yaml", text);
    return ReadDeck(DeckPath());
  }

  // The InputError message for `text`, or a test failure when the deck is accepted.
  std::string ErrorOf(const std::string& text) const {
    try {
      Read(text);
    } catch (const InputError& error) {
      return error.what();
    }
    ADD_FAILURE() << "the deck was accepted:\n" << text;
    return "";
  }

  // "<deck>:line:col: "
  std::string At(int line, int column) const {
    return DeckPath() + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  }

  // kValidDeck with `from` (which must occur) replaced by `to`.
  static std::string Edit(const std::string& from, const std::string& to,
                          std::string text = kValidDeck) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the deck";
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  }

  // Writes a 2-D dataset, or with a third dimension a 3-D one, creating groups on the way.
  void WriteHdf5(const std::string& file, const std::string& dataset,
                 const std::vector<hsize_t>& dims, const std::vector<double>& values) const {
    const std::string path = (dir_ / file).string();
    const hid_t id = fs::exists(path) ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                                      : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT,
                                                  H5P_DEFAULT);
    ASSERT_GE(id, 0);
    const hid_t links = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(links, 1);
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t set = H5Dcreate2(id, dataset.c_str(), H5T_IEEE_F64LE, space, links, H5P_DEFAULT,
                                 H5P_DEFAULT);
    ASSERT_GE(set, 0);
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    H5Dclose(set);
    H5Sclose(space);
    H5Pclose(links);
    H5Fclose(id);
  }

  fs::path dir_;
};

// Reading is parsing, not arithmetic: values must come through exactly.
TEST_F(DeckReaderTest, ReadsEverySectionOfAValidDeck) {
  const Deck dut = Read(kValidDeck);
  EXPECT_EQ(dut.path, DeckPath());
  EXPECT_EQ(dut.text, kValidDeck);
  const AeroelasticPlant& plant = dut.plant;
  EXPECT_EQ(plant.name, "test section");
  EXPECT_EQ(plant.units.name, "SI");
  EXPECT_EQ(plant.units.force, "N");
  ASSERT_EQ(plant.structure.coordinates, (std::vector<std::string>{"h/b", "alpha"}));
  EXPECT_EQ(plant.structure.mass(0, 1), 0.1);
  EXPECT_EQ(plant.structure.mass(1, 1), 0.24);
  EXPECT_EQ(plant.structure.stiffness(0, 0), 0.16);
  EXPECT_EQ(plant.structure.damping, Eigen::MatrixXd::Zero(2, 2));
  EXPECT_EQ(plant.structure.structural_damping.size(), 0);
  EXPECT_EQ(plant.structure.mass_sc.rows(), 2);
  EXPECT_EQ(plant.structure.mass_sc.cols(), 0);
  ASSERT_EQ(plant.tables.size(), 1u);
  const AeroTable& table = plant.tables[0];
  ASSERT_EQ(table.reduced_frequencies, (std::vector<double>{0.0, 0.5, 1.0}));
  ASSERT_EQ(table.matrices.size(), 3u);
  for (int n = 0; n < 3; ++n) {
    for (int i = 1; i <= 2; ++i) {
      for (int j = 1; j <= 2; ++j) {
        const double k = table.reduced_frequencies[n];
        EXPECT_EQ(table.matrices[n](i - 1, j - 1),
                  std::complex<double>(TableRe(k, i, j), TableIm(k, i, j)));
      }
    }
  }
  ASSERT_EQ(dut.fits.size(), 2u);
  EXPECT_EQ(dut.fits[0].kind, "roger");
  EXPECT_EQ(dut.fits[0].lags, std::vector<double>{0.2});
  EXPECT_EQ(dut.fits[1].name, "pade");
  EXPECT_EQ(dut.fits[1].numerator_order, 2);
  EXPECT_EQ(dut.fits[1].denominator_order, 1);
  EXPECT_EQ(dut.fits[1].iterations, 10);
  ASSERT_TRUE(dut.flutter.has_value());
  EXPECT_EQ(dut.flutter->density, 1.225);
  ASSERT_EQ(dut.flutter->velocities.size(), 40u);
  // 10, 20, ..., 400: the speeds of the sweep are linear in the index.
  for (size_t i = 0; i < 40; ++i) {
    EXPECT_NEAR(dut.flutter->velocities[i], 10.0 * (i + 1), 1e-12) << i;
  }
  EXPECT_TRUE(dut.flutter->pk);
  ASSERT_EQ(dut.simulations.size(), 1u);
  const SimulationSpec& simulation = dut.simulations[0];
  EXPECT_EQ(simulation.fit, "pade");
  EXPECT_FALSE(simulation.velocity.has_value());
  EXPECT_EQ(simulation.flutter_fraction, 0.9);
  EXPECT_EQ(simulation.density, 1.225);  // from the flutter block
  EXPECT_EQ(simulation.duration, 0.5);
  EXPECT_EQ(simulation.rtol, 1e-8);
  ASSERT_EQ(simulation.initial_conditions.size(), 1u);
  EXPECT_EQ(simulation.initial_conditions[0].coordinate, "alpha");
  EXPECT_EQ(simulation.initial_conditions[0].displacement, 0.01);
  EXPECT_EQ(simulation.initial_conditions[0].velocity, 0.0);
  EXPECT_EQ(dut.outputs.hdf5, "out.h5");
  EXPECT_EQ(dut.outputs.json, "");
}

TEST_F(DeckReaderTest, ReadsInlineAndDiagonalForms) {
  const std::string inline_table = R"(      Q:
        - {k: 0.0, re: [[1, 2], [3, 4]], im: [[0, 0], [0, 0]]}
        - {k: 0.5, re: [[5, 6], [7, 8]], im: {diagonal: [-1, -2]}}
        - {k: 1.0, re: [[5, 6], [7, 8]], im: [[-1, 0], [0, -2]]})";
  std::string text = Edit("      reduced_frequencies: [0.0, 0.5, 1.0]\n      Q: {csv: gaf.csv}",
                          inline_table);
  text = Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: {diagonal: [2.0, 0.5]}", text);
  const Deck dut = Read(text);
  EXPECT_EQ(dut.plant.structure.mass, Eigen::Vector2d(2.0, 0.5).asDiagonal().toDenseMatrix());
  const AeroTable& table = dut.plant.tables[0];
  ASSERT_EQ(table.reduced_frequencies, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(table.matrices[0](1, 0), std::complex<double>(3.0, 0.0));
  EXPECT_EQ(table.matrices[1](1, 1), std::complex<double>(8.0, -2.0));
  EXPECT_EQ(table.matrices[1](0, 1), std::complex<double>(6.0, 0.0));
}

TEST_F(DeckReaderTest, ReadsHdf5MatricesAndTables) {
  WriteHdf5("model.h5", "/structure/M", {2, 2}, {1.0, 0.1, 0.1, 0.24});
  std::vector<double> re, im;
  const std::vector<double> k = {0.0, 0.5, 1.0};
  for (double kn : k) {
    for (int i = 1; i <= 2; ++i) {
      for (int j = 1; j <= 2; ++j) {
        re.push_back(TableRe(kn, i, j));
        im.push_back(TableIm(kn, i, j));
      }
    }
  }
  WriteHdf5("model.h5", "/aero/mach0/real", {3, 2, 2}, re);
  WriteHdf5("model.h5", "/aero/mach0/imag", {3, 2, 2}, im);
  std::string text = Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: {hdf5: \"model.h5:/structure/M\"}");
  text = Edit("Q: {csv: gaf.csv}", "Q: {hdf5: \"model.h5:/aero/mach0\"}", text);
  const Deck dut = Read(text);
  EXPECT_EQ(dut.plant.structure.mass(0, 1), 0.1);
  EXPECT_EQ(dut.plant.structure.mass(1, 0), 0.1);
  EXPECT_EQ(dut.plant.structure.mass(1, 1), 0.24);
  const AeroTable& table = dut.plant.tables[0];
  ASSERT_EQ(table.matrices.size(), 3u);
  EXPECT_EQ(table.matrices[2](1, 0), std::complex<double>(TableRe(1.0, 2, 1), TableIm(1.0, 2, 1)));
  EXPECT_EQ(table.matrices[1](0, 1), std::complex<double>(TableRe(0.5, 1, 2), TableIm(0.5, 1, 2)));

  // Without the deck's list, the group must carry its own reduced frequencies.
  const std::string no_list = Edit("      reduced_frequencies: [0.0, 0.5, 1.0]\n", "", text);
  EXPECT_TRUE(Contains(ErrorOf(no_list), "missing required key aerodynamics.tables[0].reduced_"
                                          "frequencies: the HDF5 group in '"));
  WriteHdf5("model.h5", "/aero/mach0/reduced_frequencies", {3}, k);
  EXPECT_EQ(Read(no_list).plant.tables[0].reduced_frequencies, k);
}

TEST_F(DeckReaderTest, ReadsControlSurfacesAndTheirCouplings) {
  WriteFile("gaf3.csv", GafCsv({0.0, 0.5, 1.0}, 2, 3));
  std::string text = Edit("  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n",
                          "  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n"
                          "  control_surfaces: [flap]\n"
                          "  mass_sc: [[0.01], [0.02]]\n"
                          "  structural_damping: [0.02, 0.03]\n");
  text = Edit("gaf.csv", "gaf3.csv", text);
  const Deck dut = Read(text);
  const ModalStructure& structure = dut.plant.structure;
  EXPECT_EQ(structure.control_surfaces, std::vector<std::string>{"flap"});
  EXPECT_EQ(structure.mass_sc, Eigen::Vector2d(0.01, 0.02));
  EXPECT_EQ(structure.stiffness_sc, Eigen::MatrixXd::Zero(2, 1));
  EXPECT_EQ(structure.structural_damping, Eigen::Vector2d(0.02, 0.03));
  EXPECT_EQ(dut.plant.tables[0].matrices[1](1, 2),
            std::complex<double>(TableRe(0.5, 2, 3), TableIm(0.5, 2, 3)));
  // The Q of a deck with a control surface has a third column.
  EXPECT_TRUE(Contains(ErrorOf(Edit("gaf3.csv", "gaf.csv", text)),
              "gaf.csv: aerodynamics.tables[0].Q: no entry for k = 0, i = 1, j = 3"));
}

TEST_F(DeckReaderTest, ReportsYamlSyntaxErrorsWithPosition) {
  const std::string message = ErrorOf(Edit("[0.1, 0.24]]", "[0.1, 0.24]"));
  EXPECT_TRUE(Contains(message, DeckPath() + ":"));
  EXPECT_TRUE(Contains(message, "YAML syntax error"));
}

TEST_F(DeckReaderTest, RejectsUnknownKeysAtEveryLevelWithSuggestion) {
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"structure:", "structur:", "unknown key structur; did you mean 'structure'?"},
      {"  stiffness:", "  stifness:", "unknown key structure.stifness; did you mean 'stiffness'?"},
      {"  semichord:", "  semichords:", "unknown key aerodynamics.semichords; did you mean 'semichord'?"},
      {"    - mach:", "    - Mach:", "unknown key aerodynamics.tables[0].Mach; did you mean 'mach'?"},
      {"Q: {csv: gaf.csv}", "Q: {cvs: gaf.csv}", "unknown key aerodynamics.tables[0].Q.cvs; did you mean 'csv'?"},
      {"lags: [0.2]", "lag: [0.2]", "unknown key fits[0].lag; did you mean 'lags'?"},
      {"numerator_order: 2", "numerater_order: 2", "unknown key fits[1].numerater_order; did you mean 'numerator_order'?"},
      {"{density: 1.225", "{densty: 1.225", "unknown key analyses.flutter.densty; did you mean 'density'?"},
      {"{from: 10", "{form: 10", "unknown key analyses.flutter.velocities.form; did you mean 'from'?"},
      {"duration: 0.5", "duraton: 0.5", "unknown key analyses.simulations[0].duraton; did you mean 'duration'?"},
      {"{coordinate: alpha", "{coordnate: alpha", "unknown key analyses.simulations[0].initial_conditions[0].coordnate; did you mean 'coordinate'?"},
      {"{hdf5: out.h5}", "{hdf: out.h5}", "unknown key outputs.hdf; did you mean 'hdf5'?"},
      {"units: SI", "units: {length: m, mas: kg, time: s, force: N}", "unknown key units.mas; did you mean 'mass'?"},
      {"  simulations:", "  simulation:", "unknown key analyses.simulation; did you mean 'simulations'?"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    EXPECT_TRUE(Contains(ErrorOf(Edit(c.from, c.to)), c.expected));
  }
  // A key of the other fit kind would be ignored; it is rejected instead.
  EXPECT_TRUE(Contains(ErrorOf(Edit("lags: [0.2]", "lags: [0.2], iterations: 3")),
              "unknown key fits[0].iterations (allowed here: name, kind, mach, lags)"));
}

TEST_F(DeckReaderTest, RejectsUnknownTopLevelKeyWithoutCloseMatch) {
  const std::string message = ErrorOf(std::string(kValidDeck) + "fcs: {segments: []}\n");
  EXPECT_EQ(message, At(23, 1) + "unknown key fcs (allowed here: adam_deck, name, units, structure, "
                                 "aerodynamics, fits, analyses, outputs)");
}

TEST_F(DeckReaderTest, RejectsDuplicatedKeys) {
  EXPECT_EQ(ErrorOf(Edit("  semichord: 1.0\n", "  semichord: 1.0\n  semichord: 2.0\n")),
            At(10, 3) + "duplicated key aerodynamics.semichord");
}

TEST_F(DeckReaderTest, ReportsMissingRequiredKeysAtTheirMap) {
  EXPECT_EQ(ErrorOf(Edit("  mass: [[1.0, 0.1], [0.1, 0.24]]\n", "")),
            At(5, 3) + "missing required key structure.mass in the map structure");
  EXPECT_EQ(ErrorOf(Edit("units: SI\n", "")),
            At(1, 1) + "missing required key units");
  EXPECT_TRUE(Contains(ErrorOf(Edit("name: below, ", "")),
              "missing required key analyses.simulations[0].name"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("flutter_fraction: 0.9, ", "")),
              "analyses.simulations[0] needs exactly one of velocity or "
                        "flutter_fraction; found neither"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("flutter_fraction: 0.9, ", "flutter_fraction: 0.9, velocity: 100, ")),
              "found both"));
}

TEST_F(DeckReaderTest, RejectsWrongTypes) {
  EXPECT_EQ(ErrorOf(Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: heavy")),
            At(6, 9) + "structure.mass must be a matrix: [[row], ...], {diagonal: [...]}, {csv: "
                       "file} or {hdf5: \"file.h5:/dataset\"}; found 'heavy'");
  EXPECT_EQ(ErrorOf(Edit("semichord: 1.0", "semichord: [1.0]")),
            At(9, 14) + "aerodynamics.semichord must be a number; found a sequence of 1 items");
  EXPECT_TRUE(Contains(ErrorOf(Edit("count: 40", "count: 40.5")),
              "analyses.flutter.velocities.count must be an integer; found '40.5'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("count: 40}", "count: 40}, pk: maybe")),
              "analyses.flutter.pk must be true or false; found 'maybe'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("[0.1, 0.24]]", "[0.1, x]]")),
              "structure.mass[1][1] must be a number; found 'x'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("kind: pade", "kind: loewner")),
              "fits[1].kind must be one of roger, pade; found 'loewner'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("duration: 0.5", "duration: 0.5, linear_solver: dens")),
              "must be one of auto, dense, klu, modal; found 'dens'; did you mean 'dense'?"));
  EXPECT_TRUE(Contains(ErrorOf("- just\n- a list\n"),
              "the deck must be a map with keys adam_deck, name"));
}

TEST_F(DeckReaderTest, RejectsWrongShapes) {
  EXPECT_EQ(ErrorOf(Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: [[1.0, 0.1, 0], [0.1, 0.24, 0]]")),
            At(6, 9) + "structure.mass must be 2x2 (one row and column per coordinate); found 2x3");
  EXPECT_EQ(ErrorOf(Edit("[0.1, 0.24]]", "[0.1]]")),
            At(6, 22) + "structure.mass[1] has 1 values; structure.mass[0] has 2");
  WriteFile("k3.csv", "1, 0, 0\n0, 1, 0\n");
  EXPECT_TRUE(Contains(ErrorOf(Edit("stiffness: [[0.16, 0.0], [0.0, 0.24]]", "stiffness: {csv: k3.csv}")),
              "structure.stiffness must be 2x2 (one row and column per coordinate); "
                        "found 2x3 in '" + (dir_ / "k3.csv").string() + "'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n",
                           "  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n  structural_damping: [0.02]\n")),
              "structure.structural_damping must have 2 values (one per coordinate); found 1"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n",
                           "  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n  coordinate_units: [rad]\n")),
              "structure.coordinate_units must have one unit per coordinate (2); found 1"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n",
                           "  stiffness: [[0.16, 0.0], [0.0, 0.24]]\n  stiffness_sc: [[1], [2]]\n")),
              "structure.stiffness_sc needs structure.control_surfaces"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("[0.0, 0.5, 1.0]", "[0.0, 0.5]")),
              "aerodynamics.tables[0].reduced_frequencies does not match the k of Q in '"));
}

TEST_F(DeckReaderTest, RejectsNonSymmetricMassAndStiffness) {
  EXPECT_EQ(ErrorOf(Edit("[[1.0, 0.1], [0.1, 0.24]]", "[[1.0, 0.1], [0.2, 0.24]]")),
            At(6, 9) + "structure.mass: matrix is not symmetric: element (1,0) = 0.2 but (0,1) = 0.1");
  EXPECT_TRUE(Contains(ErrorOf(Edit("[[0.16, 0.0], [0.0, 0.24]]", "[[0.16, 0.05], [0.0, 0.24]]")),
              At(7, 14) + "structure.stiffness: matrix is not symmetric"));
}

TEST_F(DeckReaderTest, RejectsMassThatIsNotPositiveDefinite) {
  // det [[1, 0.5], [0.5, 0.24]] = 0.24 - 0.25 < 0: one negative eigenvalue.
  EXPECT_TRUE(Contains(ErrorOf(Edit("[[1.0, 0.1], [0.1, 0.24]]", "[[1.0, 0.5], [0.5, 0.24]]")),
              At(6, 9) + "structure.mass: matrix is not positive definite: smallest "
                                   "eigenvalue -"));
}

TEST_F(DeckReaderTest, RejectsNanAndInfinityAnywhere) {
  EXPECT_EQ(ErrorOf(Edit("[0.1, 0.24]]", "[0.1, .nan]]")),
            At(6, 28) + "structure.mass[1][1] must be a finite number; found '.nan'");
  EXPECT_TRUE(Contains(ErrorOf(Edit("semichord: 1.0", "semichord: .inf")),
              "aerodynamics.semichord must be a finite number; found '.inf'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("displacement: 0.01", "displacement: -.Inf")),
              "initial_conditions[0].displacement must be a finite number; found '-.Inf'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("lags: [0.2]", "lags: [nan]")),
              "fits[0].lags[0] must be a finite number; found 'nan'"));
  WriteFile("gaf.csv", "k,i,j,re,im\n0,1,1,1,0\n0,1,2,nan,0\n");
  EXPECT_EQ(ErrorOf(kValidDeck), (dir_ / "gaf.csv").string() +
                                     ":3:7: aerodynamics.tables[0].Q: re must be a finite number; "
                                     "found 'nan'");
  WriteHdf5("bad.h5", "/M", {2, 2}, {1.0, 0.1, 0.1, std::nan("")});
  EXPECT_TRUE(Contains(ErrorOf(Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: {hdf5: \"bad.h5:/M\"}")),
              "structure.mass: dataset '/M' element (1, 1) is nan; expected finite numbers"));
}

TEST_F(DeckReaderTest, RejectsNonPositiveDensity) {
  EXPECT_EQ(ErrorOf(Edit("density: 1.225", "density: -1.225")),
            At(19, 22) + "analyses.flutter.density must be > 0; found '-1.225'");
  EXPECT_TRUE(Contains(ErrorOf(Edit("density: 1.225", "density: 0")),
              "analyses.flutter.density must be > 0; found '0'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("duration: 0.5", "duration: 0.5, density: 0")),
              "analyses.simulations[0].density must be > 0; found '0'"));
}

TEST_F(DeckReaderTest, RejectsSpeedsNotIncreasingOrNotPositive) {
  EXPECT_EQ(ErrorOf(Edit("{from: 10, to: 400, count: 40}", "[10, 50, 40]")),
            At(19, 50) + "analyses.flutter.velocities[2] = 40 must be greater than the previous "
                         "speed 50 (speeds strictly increasing)");
  EXPECT_TRUE(Contains(ErrorOf(Edit("{from: 10, to: 400, count: 40}", "[0, 50, 60]")),
              "analyses.flutter.velocities[0] must be > 0; found '0'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("{from: 10, to: 400, count: 40}", "[10, 10, 60]")),
              "velocities[1] = 10 must be greater than the previous speed 10"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("from: 10, to: 400", "from: 10, to: 5")),
              "analyses.flutter.velocities.to must be greater than from = 10; found '5'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("from: 10", "from: -10")),
              "analyses.flutter.velocities.from must be > 0; found '-10'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("flutter_fraction: 0.9", "velocity: -3")),
              "analyses.simulations[0].velocity must be > 0; found '-3'"));
}

TEST_F(DeckReaderTest, RejectsBadReducedFrequencies) {
  EXPECT_EQ(ErrorOf(Edit("[0.0, 0.5, 1.0]", "[0.0, 1.0, 0.5]")),
            At(13, 39) + "aerodynamics.tables[0].reduced_frequencies[2] = 0.5 must be greater "
                         "than the previous value 1 (reduced frequencies must be strictly "
                         "increasing)");
  EXPECT_TRUE(Contains(ErrorOf(Edit("[0.0, 0.5, 1.0]", "[0.0, 0.5, 0.5]")),
              "reduced_frequencies[2] = 0.5 is duplicated"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("[0.0, 0.5, 1.0]", "[-0.5, 0.5, 1.0]")),
              "aerodynamics.tables[0].reduced_frequencies[0] must be >= 0; found '-0.5'"));
  WriteFile("gaf.csv", "k,i,j,re,im\n-0.1,1,1,1,0\n");
  EXPECT_EQ(ErrorOf(kValidDeck), (dir_ / "gaf.csv").string() +
                                     ":2:1: aerodynamics.tables[0].Q: k must be >= 0; found -0.1");
  WriteFile("gaf.csv", "k,i,j,re,im\n0,1,1,1,0\n0,1,1,2,0\n");
  EXPECT_EQ(ErrorOf(kValidDeck), (dir_ / "gaf.csv").string() +
                                     ":3:1: aerodynamics.tables[0].Q: duplicated entry k = 0, "
                                     "i = 1, j = 1 (first on line 2)");
}

TEST_F(DeckReaderTest, RejectsRogerFitWithoutSteadyTableEntry) {
  WriteFile("gaf.csv", GafCsv({0.05, 0.5, 1.0}, 2, 2));
  EXPECT_EQ(ErrorOf(Edit("[0.0, 0.5, 1.0]", "[0.05, 0.5, 1.0]")),
            At(16, 5) + "fits[0] (roger) needs Q at k = 0; aerodynamics.tables[0] starts at k = 0.05");
}

TEST_F(DeckReaderTest, RejectsRogerLagsThatAreNotPositiveOrRepeated) {
  EXPECT_EQ(ErrorOf(Edit("lags: [0.2]", "lags: [0.2, -0.3]")),
            At(16, 44) + "fits[0].lags[1] must be > 0; found '-0.3'");
  EXPECT_TRUE(Contains(ErrorOf(Edit("lags: [0.2]", "lags: [0.2, 0]")),
              "fits[0].lags[1] must be > 0; found '0'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("lags: [0.2]", "lags: [0.2, 0.2]")),
              "fits[0].lags[1] = 0.2 repeats a lag"));
  // Four lags and A1, A2: six unknowns from the four equations of two k > 0.
  EXPECT_TRUE(Contains(ErrorOf(Edit("lags: [0.2]", "lags: [0.1, 0.2, 0.3, 0.4]")),
              "fits[0] (roger) with 4 lags needs at least 3 reduced frequencies above "
                        "k = 0; aerodynamics.tables[0] has 2"));
}

TEST_F(DeckReaderTest, RejectsPadeWithTooManyCoefficients) {
  EXPECT_EQ(ErrorOf(Edit("numerator_order: 2, denominator_order: 1",
                         "numerator_order: 10, denominator_order: 5")),
            At(17, 5) + "fits[1] (pade) has n + d + 1 = 16 coefficients per element (n = 10, "
                        "d = 5); at most 15 are allowed");
  EXPECT_TRUE(Contains(ErrorOf(Edit("denominator_order: 1", "denominator_order: 0")),
              "fits[1].denominator_order must be an integer >= 1; found '0'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("numerator_order: 2, denominator_order: 1",
                           "numerator_order: 4, denominator_order: 2")),
              "fits[1] (pade N4/D2) needs at least 4 tabulated reduced frequencies; found 3"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("denominator_order: 1", "denominator_order: 1, k_ranges: [[0, 0.6], [0.5, 1]]")),
              "fits[1].k_ranges[1] starts at 0.5, inside the previous range ending at 0.6"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("denominator_order: 1", "denominator_order: 1, k_ranges: [[0, 0.6], [0.6, 1]]")),
              "fits[1].k_ranges[1] (pade N2/D1) needs at least 2 tabulated reduced "
                        "frequencies in [0.6, 1]; found 1"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("denominator_order: 1", "denominator_order: 1, k_ranges: [[1, 0.5]]")),
              "fits[1].k_ranges[0] = [1, 0.5] must have 0 <= k_lo < k_hi"));
}

TEST_F(DeckReaderTest, RejectsFitSelectionAndNamingErrors) {
  EXPECT_TRUE(Contains(ErrorOf(Edit("kind: pade,", "kind: pade, mach: 0.8,")),
              "fits[1].mach = 0.8 matches no table; aerodynamics.tables have mach 0"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("name: pade, kind: pade", "name: roger, kind: pade")),
              "fits[1].name 'roger' is already used by fits[0]; give each fit its own name"));
}

TEST_F(DeckReaderTest, RejectsSimulationOfUnknownFit) {
  EXPECT_EQ(ErrorOf(Edit("fit: pade", "fit: pad")),
            At(21, 26) + "analyses.simulations[0].fit 'pad' names no fit; did you mean 'pade'? "
                         "(fits: roger, pade)");
}

TEST_F(DeckReaderTest, RejectsSimulationSettingsThatCannotRun) {
  EXPECT_TRUE(Contains(ErrorOf(Edit("  flutter: {density: 1.225, velocities: {from: 10, to: 400, count: 40}}\n", "")),
              "analyses.simulations[0].flutter_fraction needs analyses.flutter"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("output_step: 0.001", "output_step: 1")),
              "analyses.simulations[0].output_step must be at most the duration 0.5; found '1'"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("name: below", "name: a/b")),
              "analyses.simulations[0].name must be a name usable as an HDF5 group"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("outputs:", "    - {name: below, fit: roger, velocity: 100}\noutputs:")),
              "analyses.simulations[1].name 'below' is already used by analyses.simulations[0]"));
}

TEST_F(DeckReaderTest, RejectsInitialConditionOnUnknownCoordinate) {
  EXPECT_EQ(ErrorOf(Edit("{coordinate: alpha", "{coordinate: alfa")),
            At(21, 124) + "analyses.simulations[0].initial_conditions[0].coordinate must be one "
                          "of h/b, alpha; found 'alfa'; did you mean 'alpha'?");
  EXPECT_TRUE(Contains(ErrorOf(Edit("displacement: 0.01}", "displacement: 0.01}, {coordinate: alpha}")),
              "initial_conditions[1].coordinate 'alpha' already has an initial condition"));
}

TEST_F(DeckReaderTest, NamesTheResolvedPathOfAMissingFile) {
  EXPECT_EQ(ErrorOf(Edit("gaf.csv", "tables/missing.csv")),
            At(14, 16) + "aerodynamics.tables[0].Q: cannot open CSV file '" +
                (dir_ / "tables" / "missing.csv").string() + "' (no such file)");
  EXPECT_EQ(ErrorOf(Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: {hdf5: \"../none.h5:/M\"}")),
            At(6, 16) + "structure.mass: cannot open HDF5 file '" +
                (dir_.parent_path() / "none.h5").string() + "' (no such file)");
}

TEST_F(DeckReaderTest, NamesAMissingHdf5Dataset) {
  WriteHdf5("model.h5", "/structure/M", {2, 2}, {1.0, 0.1, 0.1, 0.24});
  EXPECT_EQ(ErrorOf(Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: {hdf5: \"model.h5:/structure/K\"}")),
            At(6, 16) + "structure.mass: no dataset '/structure/K' in HDF5 file '" +
                (dir_ / "model.h5").string() + "'");
  EXPECT_TRUE(Contains(ErrorOf(Edit("Q: {csv: gaf.csv}", "Q: {hdf5: \"model.h5:/aero\"}")),
              "aerodynamics.tables[0].Q: no group '/aero' in HDF5 file"));
  EXPECT_TRUE(Contains(ErrorOf(Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: {hdf5: model.h5}")),
              "structure.mass.hdf5 must be \"file.h5:/path/in/file\"; found 'model.h5'"));
  WriteFile("text.h5", "not hdf5");
  EXPECT_TRUE(Contains(ErrorOf(Edit("mass: [[1.0, 0.1], [0.1, 0.24]]", "mass: {hdf5: \"text.h5:/M\"}")),
              "text.h5' is not an HDF5 file"));
}

TEST_F(DeckReaderTest, ReportsTheCsvLineOfABadRow) {
  WriteFile("k.csv", "# stiffness\n0.16, 0.0\n\n0.0; 0.24\n");
  EXPECT_EQ(ErrorOf(Edit("stiffness: [[0.16, 0.0], [0.0, 0.24]]", "stiffness: {csv: k.csv}")),
            (dir_ / "k.csv").string() + ":4:1: structure.stiffness: row 2 has 1 values; row 1 "
                                        "(line 2) has 2");
  WriteFile("gaf.csv", "k,i,j,re,im\n0,1,3,1,0\n");
  EXPECT_EQ(ErrorOf(kValidDeck), (dir_ / "gaf.csv").string() +
                                     ":2:5: aerodynamics.tables[0].Q: j (column) must be an integer "
                                     "in 1..2; found '3'");
  WriteFile("gaf.csv", "k,row,col,re,im\n");
  EXPECT_TRUE(Contains(ErrorOf(kValidDeck), "gaf.csv:1:1: aerodynamics.tables[0].Q: expected the "
                                             "header line 'k,i,j,re,im'; found 'k,row,col,re,im'"));
  WriteFile("gaf.csv", "k,i,j,re,im\n0,1,1,1\n");
  EXPECT_TRUE(Contains(ErrorOf(kValidDeck), "gaf.csv:2:1: aerodynamics.tables[0].Q: expected 5 "
                                             "values (k,i,j,re,im); found 4"));
}

TEST_F(DeckReaderTest, RejectsUnsupportedVersion) {
  EXPECT_EQ(ErrorOf(Edit("adam_deck: 1", "adam_deck: 2")),
            At(1, 12) + "unsupported adam_deck version 2; this adam reads version 1");
  EXPECT_EQ(ErrorOf(Edit("adam_deck: 1\n", "")),
            At(1, 1) + "missing required key adam_deck (this adam reads adam_deck: 1)");
}

TEST_F(DeckReaderTest, RejectsUnknownOrInconsistentUnits) {
  EXPECT_EQ(ErrorOf(Edit("units: SI", "units: ft-slg-s")),
            At(3, 8) + "units must be one of SI, ft-slug-s, in-lbf-s, mm-t-s or a map {length, "
                       "mass, time, force}; found 'ft-slg-s'; did you mean 'ft-slug-s'?");
  EXPECT_TRUE(Contains(ErrorOf(Edit("units: SI", "units: {length: furlong, mass: kg, time: s, force: N}")),
              "units.length must be one of m, cm, mm, ft, in; found 'furlong'"));
  // 1 lbm * ft / s^2 = 0.138 N, not one pound-force.
  EXPECT_TRUE(Contains(ErrorOf(Edit("units: SI", "units: {length: ft, mass: lbm, time: s, force: lbf}")),
              "units are not consistent: 1 lbf = 4.44822 N but 1 lbm*ft/s^2 = 0.138255 N"));
  const Deck dut = Read(Edit("units: SI", "units: {length: in, mass: lbf*s^2/in, time: s, force: lbf}"));
  EXPECT_EQ(dut.plant.units.name, "in-lbf*s^2/in-s");
  EXPECT_EQ(dut.plant.units.velocity(), "in/s");
  EXPECT_EQ(Read(Edit("units: SI", "units: ft-slug-s")).plant.units.mass, "slug");
}

TEST_F(DeckReaderTest, ReportsAMissingDeckFile) {
  try {
    ReadDeck((dir_ / "nowhere.yaml").string());
    ADD_FAILURE() << "a missing deck was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              (dir_ / "nowhere.yaml").string() + ": cannot open the deck file (no such file)");
  }
}

// The full example of docs/input-format.md must stay a valid deck: it is read from the
// document itself, with its table generated by adam's own typical-section code.
TEST_F(DeckReaderTest, DocumentedExampleIsAValidDeck) {
  std::ifstream doc(std::string(ADAM_SOURCE_DIR) + "/docs/input-format.md");
  ASSERT_TRUE(doc.good());
  std::stringstream text;
  text << doc.rdbuf();
  const std::string markdown = text.str();
  const size_t section = markdown.find("## A full example");
  ASSERT_NE(section, std::string::npos);
  const size_t begin = markdown.find("```yaml\n", section);
  const size_t end = markdown.find("```\n", begin + 8);
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const std::vector<double> k = {0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5,
                                 0.6, 0.7, 0.8, 1, 1.2, 1.5, 2, 2.5, 3};
  const AeroelasticPlant section_model = MakeTypicalSection(TypicalSectionParameters(), k);
  WriteCsvAeroTable((dir_ / "hp_gaf0.csv").string(), section_model.tables[0], "");
  const Deck dut = Read(markdown.substr(begin + 8, end - begin - 8));
  // The example's matrices are those of the default (TS-HP) section, typed to 17 digits.
  const double kTypedDigits = 1e-15;
  EXPECT_TRUE(dut.plant.structure.mass.isApprox(section_model.structure.mass, kTypedDigits));
  EXPECT_TRUE(dut.plant.structure.stiffness.isApprox(section_model.structure.stiffness, kTypedDigits));
  EXPECT_EQ(dut.plant.tables[0].reduced_frequencies, k);
  EXPECT_EQ(dut.flutter->velocities.size(), 200u);
  EXPECT_EQ(dut.flutter->velocities.back(), 400.0);
  EXPECT_EQ(dut.simulations[1].density, 1.225);
  EXPECT_EQ(*dut.simulations[1].velocity, 230.0);
}

}  // namespace
}  // namespace adam
