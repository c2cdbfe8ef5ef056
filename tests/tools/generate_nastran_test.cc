// `adam generate nastran` (tools/cli/generate_nastran.h): from a Nastran-style model (the
// Hodges & Pierce section in its normal modes, in in-lbf-s, an f06 excerpt and an OP4 QHH),
// one command writes a deck whose p-k flutter speed is the section's in SI, and `adam flutter`
// runs it.
#include "tools/cli/commands.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "inputs/deck.h"
#include "inputs/matrix_source.h"
#include "inputs/op4.h"
#include "models/pk_method.h"
#include "models/typical_section.h"
#include "outputs/op4_writer.h"
#include "tests/nastran_f06_excerpt.h"
#include "tests/scratch_directory.h"
#include "tools/cli/usage_error.h"

namespace adam {
namespace {

constexpr double kInchesPerMeter = 1.0 / 0.0254;
constexpr double kKgPerSlinch = 4.4482216152605 / 0.0254;
const std::vector<double> kReducedFrequencies = {0.001, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4,
                                                 0.5,   0.6,  0.8, 1.0,  1.5, 2.0};

double PkFlutterSpeed(const AeroelasticPlant& plant, double density, double v_from, double v_to) {
  FlutterOptions options;
  options.density = density;
  for (int n = 0; n <= 30; ++n) options.velocities.push_back(v_from + (v_to - v_from) * n / 30.0);
  for (const Crossing& crossing : RunPkAnalysis(plant, plant.tables[0], options).crossings) {
    if (crossing.kind == Crossing::Kind::kFlutter) return crossing.speed;
  }
  return 0.0;
}

class GenerateNastranTest : public adam::testing::ScratchDirectoryTest {
 protected:
  // Writes wing.f06 and qhh.op4 for the Hodges & Pierce section in its normal modes
  // (Phi^T M Phi = I in SI), in in-lbf-s: generalized masses and stiffnesses scale by
  // slinch in^2 / (kg m^2), QHH = A_ref Phi^T Q Phi in^3 / m^3.
  void WriteNastranModel(const AeroelasticPlant& si) const {
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(
        si.structure.stiffness, si.structure.mass);
    const Eigen::MatrixXd phi = modes.eigenvectors();
    const double energy = kInchesPerMeter * kInchesPerMeter / kKgPerSlinch;
    std::string f06 = adam::testing::F06PageHeader(7) + adam::testing::F06EigenvalueTitle();
    for (int i = 0; i < 2; ++i) {
      f06 += adam::testing::F06EigenvalueRow(i + 1, std::sqrt(modes.eigenvalues()(i)), energy);
    }
    std::ofstream(Path("wing.f06")) << f06;
    std::vector<op4::Matrix> qhh;
    const double force = si.reference.reference_area * std::pow(kInchesPerMeter, 3);
    const Eigen::MatrixXcd phi_c = phi.cast<std::complex<double>>();
    for (const Eigen::MatrixXcd& q : si.tables[0].matrices) {
      qhh.push_back({"QHH", 1, 4, phi_c.transpose() * q * phi_c * force});
    }
    WriteOp4(Path("qhh.op4"), qhh, Op4WriteOptions());
  }

  std::vector<std::string> Arguments(const std::string& extra) const {
    std::string k;
    for (double value : kReducedFrequencies) k += (k.empty() ? "" : ",") + FormatRoundTrip(value);
    const double density = 1.225 / kKgPerSlinch / std::pow(kInchesPerMeter, 3);
    std::istringstream words(
        "generate nastran --op4 " + Path("qhh.op4") + " --f06 " + Path("wing.f06") + " --refc " +
        FormatRoundTrip(2.0 * kInchesPerMeter) + " --mach 0 --k " + k + " --density " +
        FormatRoundTrip(density) + " --v-max " + FormatRoundTrip(300.0 * kInchesPerMeter) +
        " --v-count 40 -o " + Path("wing.yaml") + extra);
    return {std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
  }
};

TEST_F(GenerateNastranTest, DeckGivesTheSectionsFlutterSpeed) {
  const AeroelasticPlant si = MakeTypicalSection(HodgesPierceSection(), kReducedFrequencies);
  WriteNastranModel(si);
  ASSERT_EQ(cli::Dispatch(Arguments("")), 0);
  const Deck deck = ReadDeck(Path("wing.yaml"));
  EXPECT_EQ(deck.plant.structure.coordinates[0].rfind("mode1_", 0), 0u);
  EXPECT_EQ(deck.plant.reference.semichord, kInchesPerMeter);
  ASSERT_EQ(deck.plant.tables.size(), 1u);
  EXPECT_EQ(deck.plant.tables[0].zero_frequency_from_k, 0.001);

  // The reference: the section itself in SI, Q(0) by the same rule (Re Q at k = 0.001).
  AeroelasticPlant reference = si;
  AeroTable& table = reference.tables[0];
  table.reduced_frequencies.insert(table.reduced_frequencies.begin(), 0.0);
  table.matrices.insert(table.matrices.begin(),
                        table.matrices.front().real().cast<std::complex<double>>());
  const double v_si = PkFlutterSpeed(reference, 1.225, 60.0, 300.0);
  ASSERT_GT(v_si, 60.0);
  const double v_nastran = PkFlutterSpeed(deck.plant, deck.flutter->density,
                                          60.0 * kInchesPerMeter, 300.0 * kInchesPerMeter);
  // The f06 prints 7 digits (E20.6): generalized masses and stiffnesses are rounded by up to
  // 5e-7, which moves the flutter speed by about as much; 1e-5 leaves a margin of 20.
  EXPECT_NEAR(v_nastran / kInchesPerMeter, v_si, 1e-5 * v_si);

  // The second command: the deck runs.
  const std::string command = "cd '" + dir_.string() + "' && '" + ADAM_BINARY_DIR +
                              "/tools/adam' flutter wing.yaml > adam.log 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream log(Path("adam.log"));
  const std::string output{std::istreambuf_iterator<char>(log), std::istreambuf_iterator<char>()};
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  EXPECT_NE(output.find("flutter    roger_mach_0"), std::string::npos) << output;
}

TEST_F(GenerateNastranTest, ExtraPointsBecomeControlSurfaces) {
  const AeroelasticPlant si = MakeTypicalSection(HodgesPierceSection(), kReducedFrequencies);
  WriteNastranModel(si);
  // The same QHH with an extra point: a third row and column.
  std::vector<op4::Matrix> h_set = ReadOp4(Path("qhh.op4"), {"test", "QHH"});
  for (op4::Matrix& q : h_set) {
    Eigen::MatrixXcd bigger = Eigen::MatrixXcd::Zero(3, 3);
    bigger.topLeftCorner(2, 2) = q.values;
    bigger(0, 2) = {0.5, 0.25};
    q.values = bigger;
  }
  WriteOp4(Path("qhh.op4"), h_set, Op4WriteOptions());
  ASSERT_EQ(cli::Dispatch(Arguments("")), 0);
  const Deck deck = ReadDeck(Path("wing.yaml"));
  EXPECT_EQ(deck.plant.structure.control_surfaces, std::vector<std::string>({"extra_point_1"}));
  ASSERT_EQ(deck.plant.tables[0].num_columns(), 3);
  EXPECT_EQ(deck.plant.tables[0].num_rows(), 2);
  EXPECT_EQ(deck.plant.tables[0].matrices[1](0, 2), std::complex<double>(0.5, 0.25));
}

TEST_F(GenerateNastranTest, MachKPairsComeFromTheF06Echo) {
  WriteNastranModel(MakeTypicalSection(HodgesPierceSection(), kReducedFrequencies));
  // The sorted bulk data echo of MKAERO1 entries: Machs, then a continuation with the k (at
  // most 8 per entry, so two entries for the 13 k of the OP4).
  std::string echo = "                                 S O R T E D   B U L K   D A T A   E C H O\n"
                     "                 ENTRY\n"
                     "                 COUNT        .   1  ..   2  ..   3  ..\n";
  auto card = [](int count, const std::string& fields) {
    char line[160];
    std::snprintf(line, sizeof line, "%19d-        %s\n", count, fields.c_str());
    return std::string(line);
  };
  echo += card(40, "MKAERO1 0.                                                              +M1");
  echo += card(41, "+M1     .001    .05     .1      .15     .2      .3      .4      .5");
  echo += card(42, "MKAERO1 0.                                                              +M2");
  echo += card(43, "+M2     .6      .8      1.      1.5     2.");
  std::ofstream(Path("wing.f06"), std::ios::app) << echo;
  std::vector<std::string> args = Arguments("");
  // Leave out --mach and --k.
  for (const char* option : {"--mach", "--k"}) {
    const auto at = std::find(args.begin(), args.end(), option);
    args.erase(at, at + 2);
  }
  ASSERT_EQ(cli::Dispatch(args), 0);
  const Deck deck = ReadDeck(Path("wing.yaml"));
  std::vector<double> expected = kReducedFrequencies;
  expected.insert(expected.begin(), 0.0);  // Q(0) from the lowest k
  EXPECT_EQ(deck.plant.tables[0].reduced_frequencies, expected);
}

TEST_F(GenerateNastranTest, CountsThatDoNotFitAreUsageErrors) {
  WriteNastranModel(MakeTypicalSection(HodgesPierceSection(), kReducedFrequencies));
  try {
    cli::Dispatch(Arguments(" --mach 0,0.5"));
    FAIL() << "no UsageError";
  } catch (const cli::UsageError& error) {
    EXPECT_NE(std::string(error.what()).find("the (Mach, k) list gives 26 (Mach, k) pairs but '" +
                                             Path("qhh.op4") + "' holds 13 matrices QHH"),
              std::string::npos)
        << error.what();
  }
  EXPECT_THROW(cli::Dispatch(Arguments(" --modes 1:3")), cli::UsageError);
}

}  // namespace
}  // namespace adam
