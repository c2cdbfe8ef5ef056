// WriteDeck (inputs/deck_writer.h): ReadDeck(WriteDeck(x)) gives x back. Every number is
// written with up to 17 significant digits and read with a correctly rounded parser, so the
// round trip is exact, not merely within 1e-15; the test demands bit equality.
#include "inputs/deck_writer.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "inputs/deck.h"
#include "models/typical_section.h"

namespace adam {
namespace {

namespace fs = std::filesystem;

class DeckWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() / ("adam_deck_writer_" + test + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Case FL-3 of BENCHMARKS.md (3-DOF section with flap), made harder to write: values that
// need all 17 digits, a control surface of prescribed motion with couplings, damping, two
// Mach tables, text that must be quoted.
Deck MakeDeck() {
  const TypicalSectionParameters parameters = FlapSection();
  const std::vector<double> k = {0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0};
  Deck deck;
  deck.plant = MakeTypicalSection(parameters, k);
  deck.plant.name = "FL-3 \"flap\" section: Theodorsen & Hodges #1";
  deck.plant.units.name = "metric";  // not a named system: written as a map
  ModalStructure& structure = deck.plant.structure;
  const Eigen::Index n_s = structure.num_structural();
  structure.damping = Eigen::MatrixXd::Constant(n_s, n_s, std::sqrt(2.0) / 7.0);
  structure.structural_damping = Eigen::VectorXd::LinSpaced(n_s, 0.01, 1.0 / 3.0);
  structure.control_surfaces = {"tab"};
  structure.mass_sc = Eigen::MatrixXd::Constant(n_s, 1, M_PI * 1e-3);
  structure.damping_sc = Eigen::MatrixXd::Zero(n_s, 1);
  structure.stiffness_sc = Eigen::MatrixXd::Constant(n_s, 1, -std::exp(1.0));
  // Q needs a column for the tab: take the flap column, scaled.
  for (AeroTable& table : deck.plant.tables) {
    for (Eigen::MatrixXcd& q : table.matrices) {
      Eigen::MatrixXcd widened(n_s, n_s + 1);
      widened << q, q.col(n_s - 1) / 3.0;
      q = widened;
    }
  }
  AeroTable transonic = deck.plant.tables[0];
  transonic.mach = 0.7;
  for (Eigen::MatrixXcd& q : transonic.matrices) q *= 1.0 / std::sqrt(1.0 - 0.49);
  deck.plant.tables.push_back(transonic);

  FitSpec roger;
  roger.name = "roger";
  roger.kind = "roger";
  roger.lags = {0.1, 0.3, 0.8};
  FitSpec pade;
  pade.name = "pade split";
  pade.kind = "pade";
  pade.mach_index = 1;
  pade.numerator_order = 4;
  pade.denominator_order = 2;
  pade.iterations = 7;
  pade.k_ranges = {{0.0, 0.5}, {0.5, 3.0}};
  deck.fits = {roger, pade};

  FlutterSpec flutter;
  flutter.density = 1.225;
  for (int i = 0; i < 200; ++i) flutter.velocities.push_back(10.0 + i * 390.0 / 199.0);
  flutter.pk = false;
  flutter.speed_tolerance = 1e-10;
  deck.flutter = flutter;

  SimulationSpec below;
  below.name = "below";
  below.fit = "pade split";
  below.flutter_fraction = 0.95;
  below.density = flutter.density;
  below.duration = 0.5;
  below.output_step = 5e-4;
  below.linear_solver = "klu";
  below.initial_conditions = {{"alpha", M_PI / 180.0, 0.0}, {"h/b", 0.0, -1.0 / 3.0}};
  SimulationSpec fixed;
  fixed.name = "at 250";
  fixed.fit = "roger";
  fixed.velocity = 250.0;
  fixed.density = 0.9;
  fixed.rtol = 1e-9;
  fixed.atol = 1e-12;
  deck.simulations = {below, fixed};
  deck.outputs.hdf5 = "results/fl3.h5";
  deck.outputs.json = "fl3.json";
  return deck;
}

void ExpectSameMatrix(const Eigen::MatrixXd& expected, const Eigen::MatrixXd& actual,
                      const std::string& what) {
  ASSERT_EQ(expected.rows(), actual.rows()) << what;
  ASSERT_EQ(expected.cols(), actual.cols()) << what;
  // Exact comparison, element by element; NaN would fail it (NaN != NaN).
  for (Eigen::Index i = 0; i < expected.rows(); ++i) {
    for (Eigen::Index j = 0; j < expected.cols(); ++j) {
      EXPECT_EQ(expected(i, j), actual(i, j)) << what << " (" << i << ", " << j << ")";
    }
  }
}

TEST_F(DeckWriterTest, ReadBackGivesTheSameDeckBitForBit) {
  const Deck original = MakeDeck();
  const std::string path = (dir_ / "fl3.yaml").string();
  WriteDeck(path, original);
  EXPECT_TRUE(fs::exists(dir_ / "fl3_gaf0.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "fl3_gaf1.csv"));
  const Deck dut = ReadDeck(path);

  const AeroelasticPlant& a = original.plant;
  const AeroelasticPlant& b = dut.plant;
  EXPECT_EQ(b.name, a.name);
  EXPECT_EQ(b.units.name, a.units.name);
  EXPECT_EQ(b.units.length, a.units.length);
  EXPECT_EQ(b.units.mass, a.units.mass);
  EXPECT_EQ(b.units.time, a.units.time);
  EXPECT_EQ(b.units.force, a.units.force);
  EXPECT_EQ(b.structure.coordinates, a.structure.coordinates);
  EXPECT_EQ(b.structure.coordinate_units, a.structure.coordinate_units);
  EXPECT_EQ(b.structure.control_surfaces, a.structure.control_surfaces);
  ExpectSameMatrix(a.structure.mass, b.structure.mass, "mass");
  ExpectSameMatrix(a.structure.stiffness, b.structure.stiffness, "stiffness");
  ExpectSameMatrix(a.structure.damping, b.structure.damping, "damping");
  ExpectSameMatrix(a.structure.structural_damping, b.structure.structural_damping, "g");
  ExpectSameMatrix(a.structure.mass_sc, b.structure.mass_sc, "mass_sc");
  ExpectSameMatrix(a.structure.damping_sc, b.structure.damping_sc, "damping_sc");
  ExpectSameMatrix(a.structure.stiffness_sc, b.structure.stiffness_sc, "stiffness_sc");
  EXPECT_EQ(b.reference.semichord, a.reference.semichord);
  EXPECT_EQ(b.reference.reference_area, a.reference.reference_area);
  ASSERT_EQ(b.tables.size(), a.tables.size());
  for (size_t t = 0; t < a.tables.size(); ++t) {
    EXPECT_EQ(b.tables[t].mach, a.tables[t].mach);
    EXPECT_EQ(b.tables[t].reduced_frequencies, a.tables[t].reduced_frequencies);
    ASSERT_EQ(b.tables[t].matrices.size(), a.tables[t].matrices.size());
    for (size_t n = 0; n < a.tables[t].matrices.size(); ++n) {
      const std::string what = "Q table " + std::to_string(t) + " k index " + std::to_string(n);
      ExpectSameMatrix(a.tables[t].matrices[n].real(), b.tables[t].matrices[n].real(), what);
      ExpectSameMatrix(a.tables[t].matrices[n].imag(), b.tables[t].matrices[n].imag(), what);
    }
  }

  ASSERT_EQ(dut.fits.size(), original.fits.size());
  for (size_t f = 0; f < original.fits.size(); ++f) {
    EXPECT_EQ(dut.fits[f].name, original.fits[f].name);
    EXPECT_EQ(dut.fits[f].kind, original.fits[f].kind);
    EXPECT_EQ(dut.fits[f].mach_index, original.fits[f].mach_index);
    EXPECT_EQ(dut.fits[f].lags, original.fits[f].lags);
    EXPECT_EQ(dut.fits[f].numerator_order, original.fits[f].numerator_order);
    EXPECT_EQ(dut.fits[f].denominator_order, original.fits[f].denominator_order);
    EXPECT_EQ(dut.fits[f].iterations, original.fits[f].iterations);
    EXPECT_EQ(dut.fits[f].k_ranges, original.fits[f].k_ranges);
  }
  ASSERT_TRUE(dut.flutter.has_value());
  EXPECT_EQ(dut.flutter->density, original.flutter->density);
  EXPECT_EQ(dut.flutter->velocities, original.flutter->velocities);
  EXPECT_EQ(dut.flutter->pk, original.flutter->pk);
  EXPECT_EQ(dut.flutter->speed_tolerance, original.flutter->speed_tolerance);
  ASSERT_EQ(dut.simulations.size(), original.simulations.size());
  for (size_t s = 0; s < original.simulations.size(); ++s) {
    const SimulationSpec& x = original.simulations[s];
    const SimulationSpec& y = dut.simulations[s];
    EXPECT_EQ(y.name, x.name);
    EXPECT_EQ(y.fit, x.fit);
    EXPECT_EQ(y.velocity, x.velocity);
    EXPECT_EQ(y.flutter_fraction, x.flutter_fraction);
    EXPECT_EQ(y.density, x.density);
    EXPECT_EQ(y.duration, x.duration);
    EXPECT_EQ(y.output_step, x.output_step);
    EXPECT_EQ(y.rtol, x.rtol);
    EXPECT_EQ(y.atol, x.atol);
    EXPECT_EQ(y.linear_solver, x.linear_solver);
    ASSERT_EQ(y.initial_conditions.size(), x.initial_conditions.size());
    for (size_t i = 0; i < x.initial_conditions.size(); ++i) {
      EXPECT_EQ(y.initial_conditions[i].coordinate, x.initial_conditions[i].coordinate);
      EXPECT_EQ(y.initial_conditions[i].displacement, x.initial_conditions[i].displacement);
      EXPECT_EQ(y.initial_conditions[i].velocity, x.initial_conditions[i].velocity);
    }
  }
  EXPECT_EQ(dut.outputs.hdf5, original.outputs.hdf5);
  EXPECT_EQ(dut.outputs.json, original.outputs.json);

  // Writing what was read gives the same text: nothing is lost or reordered on the way.
  const std::string again = (dir_ / "again.yaml").string();
  WriteDeck(again, dut);
  const std::string first_text = dut.text;
  const std::string second_text = ReadDeck(again).text;
  const auto strip_csv_names = [](std::string text, const std::string& stem) {
    for (size_t at; (at = text.find(stem + "_gaf")) != std::string::npos;) text.erase(at, stem.size());
    return text;
  };
  EXPECT_EQ(strip_csv_names(second_text, "again"), strip_csv_names(first_text, "fl3"));
}

TEST_F(DeckWriterTest, WritesNamedUnitSystemsByName) {
  Deck deck = MakeDeck();
  deck.plant.units = UnitSystem();  // SI
  const std::string path = (dir_ / "si.yaml").string();
  WriteDeck(path, deck.plant, {}, std::nullopt, {}, OutputSpec());
  const Deck dut = ReadDeck(path);
  EXPECT_NE(dut.text.find("\nunits: SI\n"), std::string::npos) << dut.text;
  EXPECT_EQ(dut.plant.units.name, "SI");
  EXPECT_TRUE(dut.fits.empty());
  EXPECT_FALSE(dut.flutter.has_value());
  EXPECT_TRUE(dut.simulations.empty());
  // Zero couplings and damping are left out and read back as zeros of the right shape.
  EXPECT_EQ(dut.text.find("damping_sc"), std::string::npos);
  EXPECT_EQ(dut.plant.structure.damping_sc, Eigen::MatrixXd::Zero(3, 1));
}

TEST_F(DeckWriterTest, ThrowsWhenTheFolderDoesNotExist) {
  const Deck deck = MakeDeck();
  EXPECT_THROW(WriteDeck((dir_ / "no" / "such" / "deck.yaml").string(), deck), std::runtime_error);
}

}  // namespace
}  // namespace adam
