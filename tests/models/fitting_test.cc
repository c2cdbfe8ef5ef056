#include "models/fitting.h"

#include <cmath>
#include <complex>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "engine/errors.h"
#include "models/typical_section.h"
#include "tests/models/benchmark_sections.h"

namespace adam {
namespace {

using Complex = std::complex<double>;

// Recovering coefficients of an exact rational table: the least-squares systems have
// condition numbers of order 1e3 after scaling, so round-off ~1e-16 grows to ~1e-13.
constexpr double kRecoveryTol = 1e-11;
// A table that is exactly of the fitted form is reproduced to round-off.
constexpr double kRoundOffFitTol = 1e-12;

// The k grid of BENCHMARKS.md Case TS-HP.
const std::vector<double> kHodgesPierceGrid = {0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5,
                                               0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0};

TypicalSectionParameters HodgesPierce() {
  return test_cases::HodgesPierceSection(CirculationModel::kExact);
}

TypicalSectionParameters FlapCase() {
  return test_cases::FlapSection(CirculationModel::kExact);
}

AeroTable TableOf(const RationalFunction& q, const std::vector<double>& k) {
  AeroTable table;
  table.reduced_frequencies = k;
  for (double kk : k) table.matrices.push_back(q(Complex(0.0, kk)));
  return table;
}

std::vector<double> UniformGrid(double k_max, int intervals) {
  std::vector<double> k;
  for (int i = 0; i <= intervals; ++i) k.push_back(k_max * i / intervals);
  return k;
}

double MaxDifference(const std::vector<Eigen::MatrixXd>& a, const std::vector<Eigen::MatrixXd>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    worst = std::max(worst, (a[i] - b[i]).cwiseAbs().maxCoeff());
  }
  return worst;
}

// max_k max_ij |Qfit - Q| / max_k max_ij |Q_ij|: the "max relative fit error" of
// BENCHMARKS.md (relative to the largest element of the whole table).
double ErrorRelativeToLargestElement(const AeroTable& table, const RationalFunction& fit) {
  double worst_error = 0.0, largest = 0.0;
  for (int i = 0; i < table.num_frequencies(); ++i) {
    const Eigen::MatrixXcd error = fit(Complex(0.0, table.reduced_frequencies[i])) -
                                   table.matrices[i];
    worst_error = std::max(worst_error, error.cwiseAbs().maxCoeff());
    largest = std::max(largest, table.matrices[i].cwiseAbs().maxCoeff());
  }
  return worst_error / largest;
}

template <typename Fn>
std::string MessageOf(Fn&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// A known Roger-form function of a 2x3 (non-square) matrix with lags 0.2 and 0.7.
RogerFit KnownRoger() {
  RogerFit known;
  known.lags = {0.2, 0.7};
  for (int m = 0; m < 5; ++m) {
    Eigen::MatrixXd a(2, 3);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 3; ++j) a(i, j) = std::sin(1.0 + m + 3.0 * i + 7.0 * j) * (m + 1);
    }
    known.coefficients.push_back(a);
  }
  return known;
}

// A known N4/D2 rational function with D = 1 + 3 p + 2 p^2 (roots -0.5, -1).
PadeFit KnownPade() {
  PadeFit known;
  known.numerator_order = 4;
  known.denominator_order = 2;
  known.denominator = Eigen::Vector3d(1.0, 3.0, 2.0);
  for (int m = 0; m <= 4; ++m) {
    Eigen::MatrixXd n(3, 3);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) n(i, j) = std::cos(0.3 + 2.0 * m + 5.0 * i - 3.0 * j);
    }
    known.numerator.push_back(n);
  }
  return known;
}

TEST(FitKindName, NamesBothKinds) {
  EXPECT_EQ(FitKindName(RogerFit{}), "roger");
  EXPECT_EQ(FitKindName(PadeFit{}), "pade");
}

TEST(RogerFit, EvaluateSumsTheRogerTerms) {
  const RogerFit dut = KnownRoger();
  const Complex p(0.1, 0.6);
  Eigen::MatrixXcd expected = dut.coefficients[0] + p * dut.coefficients[1] +
                              p * p * dut.coefficients[2] +
                              p / (p + 0.2) * dut.coefficients[3] +
                              p / (p + 0.7) * dut.coefficients[4];
  EXPECT_LT((dut.Evaluate(p) - expected).norm(), 1e-14 * expected.norm());
}

TEST(FitRoger, RecoversKnownRogerTable) {
  const RogerFit known = KnownRoger();
  const AeroTable table = TableOf([&](Complex p) { return known.Evaluate(p); },
                                  {0.0, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0, 1.5, 2.0});
  RogerOptions options;
  options.lags = known.lags;
  const RogerFit dut = FitRoger(table, options);
  EXPECT_EQ(dut.coefficients[0], known.coefficients[0]);  // A0 = Q(0) exactly
  EXPECT_LT(MaxDifference(dut.coefficients, known.coefficients), kRecoveryTol);
  EXPECT_LT(dut.errors.worst_relative_to_norm(), kRoundOffFitTol);
  EXPECT_EQ(dut.k_min, 0.0);
  EXPECT_EQ(dut.k_max, 2.0);
}

TEST(FitRoger, FitsJonesTableExactlyWithJonesLags) {
  // With Jones' C(p) the typical-section table is exactly of Roger form with lags 0.0455 and
  // 0.3 (see typical_section_test): the fit must reproduce it to round-off.
  TypicalSectionParameters s = FlapCase();
  s.circulation = CirculationModel::kJones;
  const AeroTable table = MakeTypicalSection(s, kHodgesPierceGrid).tables[0];
  RogerOptions options;
  options.lags = {0.0455, 0.3};
  const RogerFit dut = FitRoger(table, options);
  EXPECT_LT(dut.errors.worst_relative_to_norm(), kRoundOffFitTol);
  EXPECT_LT(dut.errors.max_relative_to_element.maxCoeff(), kRoundOffFitTol);
  // Between the tabulated points as well.
  for (double k : {0.01, 0.33, 2.7}) {
    const Eigen::MatrixXcd exact = MakeTypicalSection(s, {k}).tables[0].matrices[0];
    EXPECT_LT((dut.Evaluate(Complex(0.0, k)) - exact).norm(), kRoundOffFitTol * exact.norm());
  }
  // A lag that is not Jones' leaves a visible error: the check above can fail.
  options.lags = {0.1, 0.3};
  EXPECT_GT(FitRoger(table, options).errors.worst_relative_to_norm(), 1e-4);
}

TEST(FitRoger, HodgesPierceExactTheodorsenFitErrorAsPublished) {
  // BENCHMARKS.md Case TS-HP: lags 0.1, 0.3, 0.8 give a max relative fit error 0.0066.
  const AeroTable table = MakeTypicalSection(HodgesPierce(), kHodgesPierceGrid).tables[0];
  RogerOptions options;
  options.lags = {0.1, 0.3, 0.8};
  const RogerFit dut = FitRoger(table, options);
  const double published_measure =
      ErrorRelativeToLargestElement(table, [&](Complex p) { return dut.Evaluate(p); });
  const double worst_norm = dut.errors.worst_relative_to_norm();
  const double worst_element = dut.errors.max_relative_to_element.maxCoeff();
  std::cout << "TS-HP Roger max relative error: to largest element " << published_measure
            << ", to norm " << worst_norm << ", to own element " << worst_element << "\n";
  // Printed to two significant digits: half a unit in the last place.
  EXPECT_NEAR(published_measure, 0.0066, 0.5e-4);
  EXPECT_LT(worst_norm, 0.01);
  EXPECT_GT(worst_element, 0.001);  // the exact C(k) is not rational: the fit is not exact
}

TEST(FitRoger, RejectsTableWithoutSteadyPoint) {
  const RogerFit known = KnownRoger();
  const AeroTable table =
      TableOf([&](Complex p) { return known.Evaluate(p); }, {0.05, 0.1, 0.5, 1.0});
  RogerOptions options;
  options.lags = {0.2};
  const std::string message = MessageOf([&] { FitRoger(table, options); });
  EXPECT_EQ(message, "Roger fit needs Q at k = 0; the table starts at k = 0.05");
  EXPECT_THROW(FitRoger(table, options), std::invalid_argument);
}

TEST(FitRoger, RejectsBadLags) {
  const RogerFit known = KnownRoger();
  const AeroTable table =
      TableOf([&](Complex p) { return known.Evaluate(p); }, {0.0, 0.1, 0.5, 1.0});
  RogerOptions options;
  options.lags = {0.2, -0.3};
  EXPECT_EQ(MessageOf([&] { FitRoger(table, options); }),
            "Roger fit: lag 2 is -0.3; lags must be finite and > 0");
  options.lags = {0.3, 0.1, 0.3};
  EXPECT_EQ(MessageOf([&] { FitRoger(table, options); }),
            "Roger fit: lags 1 and 3 are both 0.3; lags must be distinct");
  options.lags = {0.0};
  EXPECT_THROW(FitRoger(table, options), std::invalid_argument);
}

TEST(FitRoger, RejectsTooFewFrequencies) {
  // Two nonzero k give 4 equations for 2 + 3 unknowns per element.
  const RogerFit known = KnownRoger();
  const AeroTable table =
      TableOf([&](Complex p) { return known.Evaluate(p); }, {0.0, 0.1, 0.5});
  RogerOptions options;
  options.lags = {0.2, 0.5, 0.9};
  const std::string message = MessageOf([&] { FitRoger(table, options); });
  EXPECT_NE(message.find("5 unknowns per element"), std::string::npos) << message;
  EXPECT_THROW(FitRoger(table, options), NumericalError);
}

TEST(PadeFit, EvaluateDividesNumeratorByDenominator) {
  const PadeFit dut = KnownPade();
  const Complex p(-0.2, 1.3);
  Eigen::MatrixXcd n = Eigen::MatrixXcd::Zero(3, 3);
  for (int m = 0; m <= 4; ++m) n += std::pow(p, m) * dut.numerator[m];
  const Complex d = 1.0 + 3.0 * p + 2.0 * p * p;
  EXPECT_LT((dut.Evaluate(p) - n / d).norm(), 1e-14 * n.norm() / std::abs(d));
}

TEST(FitPade, RecoversKnownRationalTable) {
  const PadeFit known = KnownPade();
  const AeroTable table = TableOf([&](Complex p) { return known.Evaluate(p); },
                                  UniformGrid(2.0, 16));
  const PadeFit dut = FitPade(table, PadeOptions{});
  EXPECT_LT((dut.denominator - known.denominator).cwiseAbs().maxCoeff(), kRecoveryTol);
  EXPECT_LT(MaxDifference(dut.numerator, known.numerator), kRecoveryTol);
  EXPECT_EQ(dut.numerator[0], table.matrices[0].real());  // N_0 = Q(0) exactly
  EXPECT_LT(dut.errors.worst_relative_to_norm(), kRoundOffFitTol);
}

TEST(FitPade, SkipsZeroElementAndFitsItAsZero) {
  // An element that is zero at every k carries no denominator information; it must neither
  // spoil the common denominator nor be fitted as anything but zero.
  PadeFit known = KnownPade();
  for (Eigen::MatrixXd& n : known.numerator) n(2, 1) = 0.0;
  const AeroTable table = TableOf([&](Complex p) { return known.Evaluate(p); },
                                  UniformGrid(2.0, 16));
  const PadeFit dut = FitPade(table, PadeOptions{});
  EXPECT_LT((dut.denominator - known.denominator).cwiseAbs().maxCoeff(), kRecoveryTol);
  for (const Eigen::MatrixXd& n : dut.numerator) EXPECT_EQ(n(2, 1), 0.0);
  EXPECT_EQ(dut.errors.max_relative_to_element(2, 1), 0.0);
}

TEST(FitPade, SubRangesWithoutSteadyPointRecoverKnownTable) {
  // Away from k = 0, N_0 is a free unknown; the exact function is still recovered.
  const PadeFit known = KnownPade();
  const AeroTable table = TableOf([&](Complex p) { return known.Evaluate(p); },
                                  UniformGrid(3.0, 30));
  const std::vector<PadeFit> dut =
      FitPadeSubRanges(table, PadeOptions{}, {{0.0, 1.0}, {0.9, 3.0}});
  ASSERT_EQ(dut.size(), 2u);
  EXPECT_DOUBLE_EQ(dut[1].k_min, 0.9);
  EXPECT_DOUBLE_EQ(dut[1].k_max, 3.0);
  for (const PadeFit& fit : dut) {
    EXPECT_LT((fit.denominator - known.denominator).cwiseAbs().maxCoeff(), kRecoveryTol);
    EXPECT_LT(MaxDifference(fit.numerator, known.numerator), kRecoveryTol);
  }
}

TEST(FitPade, HodgesPierceCommonDenominatorNearPublishedRecipe) {
  // BENCHMARKS.md Case TS-HP: ADAM Pade N4/D2 with 10 Sanathanan-Koerner iterations gives the
  // common denominator 1 + 15.2861 p + 40.5445 p^2. The numbers depend on every detail of the
  // recipe (weights, which elements are averaged, where N_0 is fixed), so agreement to the
  // printed 4 decimals confirms that this is the same recipe; any change to it shows here.
  const AeroTable table = MakeTypicalSection(HodgesPierce(), kHodgesPierceGrid).tables[0];
  const PadeFit dut = FitPade(table, PadeOptions{});
  std::cout.precision(9);
  std::cout << "TS-HP Pade N4/D2 denominator: " << dut.denominator.transpose()
            << "; max relative error to largest element "
            << ErrorRelativeToLargestElement(table, [&](Complex p) { return dut.Evaluate(p); })
            << ", to norm " << dut.errors.worst_relative_to_norm() << ", to own element "
            << dut.errors.max_relative_to_element.maxCoeff() << "\n";
  constexpr double kPrintedDecimalsTol = 0.5e-4;
  EXPECT_EQ(dut.denominator(0), 1.0);
  EXPECT_NEAR(dut.denominator(1), 15.2861, kPrintedDecimalsTol);
  EXPECT_NEAR(dut.denominator(2), 40.5445, kPrintedDecimalsTol);
  EXPECT_EQ(dut.numerator[0], table.matrices[0].real());
  EXPECT_LT(dut.errors.worst_relative_to_norm(), 0.01);
}

TEST(FitPade, FlapCaseFitsWithSmallError) {
  // BENCHMARKS.md Case FL-3 uses the same recipes on the 3x3 table; both must fit it closely.
  const AeroTable table = MakeTypicalSection(FlapCase(), kHodgesPierceGrid).tables[0];
  const PadeFit pade = FitPade(table, PadeOptions{});
  RogerOptions roger_options;
  roger_options.lags = {0.1, 0.3, 0.8};
  const RogerFit roger = FitRoger(table, roger_options);
  std::cout << "FL-3 Pade N4/D2 denominator: " << pade.denominator.transpose()
            << "; max relative error to norm: Pade " << pade.errors.worst_relative_to_norm()
            << ", Roger " << roger.errors.worst_relative_to_norm() << "\n";
  EXPECT_LT(pade.errors.worst_relative_to_norm(), 0.01);
  EXPECT_LT(roger.errors.worst_relative_to_norm(), 0.01);
}

TEST(FitPade, RejectsUnstableDenominator) {
  // D = (1 - p / 0.8)(1 + p) = 1 - 0.25 p - 1.25 p^2 has the root p = +0.8.
  PadeFit unstable = KnownPade();
  unstable.denominator = Eigen::Vector3d(1.0, -0.25, -1.25);
  const AeroTable table = TableOf([&](Complex p) { return unstable.Evaluate(p); },
                                  UniformGrid(2.0, 16));
  EXPECT_EQ(MessageOf([&] { FitPade(table, PadeOptions{}); }),
            "Pade fit has an unstable denominator root +0.8 (p-plane)");
  EXPECT_THROW(FitPade(table, PadeOptions{}), NumericalError);
}

TEST(FitPade, RejectsTooManyTermsAndBadOrders) {
  const PadeFit known = KnownPade();
  const AeroTable table = TableOf([&](Complex p) { return known.Evaluate(p); },
                                  UniformGrid(2.0, 16));
  PadeOptions options;
  options.numerator_order = 10;
  options.denominator_order = 5;
  EXPECT_EQ(MessageOf([&] { FitPade(table, options); }),
            "Pade fit: n + d + 1 = 16 terms (numerator order 10, denominator order 5); at most "
            "15 allowed (ADAM Eq. 4)");
  options.numerator_order = -1;
  EXPECT_THROW(FitPade(table, options), std::invalid_argument);
}

TEST(FitPade, RejectsTooFewFrequenciesAndEmptyRange) {
  const PadeFit known = KnownPade();
  const AeroTable table = TableOf([&](Complex p) { return known.Evaluate(p); },
                                  {0.0, 0.5, 1.0});
  // Two nonzero k: 4 equations for the 4 free numerator coefficients and 2 denominator ones.
  EXPECT_THROW(FitPade(table, PadeOptions{}), NumericalError);
  PadeOptions options;
  options.k_min = 1.5;
  options.k_max = 2.0;
  EXPECT_EQ(MessageOf([&] { FitPade(table, options); }),
            "Pade fit: no reduced frequency of the table lies in [1.5, 2] (the table spans "
            "[0, 1])");
}

// The TS-HP table with and without the section's gust column (S_LE, models/typical_section.h).
AeroTable HodgesPierceTable(bool gust) {
  TypicalSectionParameters s = HodgesPierce();
  s.gust = gust;
  return MakeTypicalSection(s, kHodgesPierceGrid).tables[0];
}

// max_k |fit - table| / max_k |table| of one 1x1 table, Roger with the benchmark lags.
double RogerScalarError(const std::function<Complex(double)>& q) {
  const AeroTable table =
      TableOf([&](Complex p) { return Eigen::MatrixXcd::Constant(1, 1, q(p.imag())); },
              kHodgesPierceGrid);
  RogerOptions options;
  options.lags = {0.1, 0.3, 0.8};
  return FitRoger(table, options).errors.max_relative_to_element(0, 0);
}

TEST(FitRoger, FitsCausalLeadingEdgeSearsWellAndMidChordSearsPoorly) {
  // Why the section's gust column takes the gust at the leading edge (models/typical_section.h):
  // S_LE is causal and smooth, S (mid-chord) leads in phase by k, which no stable rational
  // function of few lags follows. Measured: 0.031 and 0.178 relative to |S(0)| = 1.
  const double leading_edge = RogerScalarError(
      [](double k) { return LeadingEdgeSearsFunction(k, CirculationModel::kExact); });
  const double mid_chord =
      RogerScalarError([](double k) { return SearsFunction(k, CirculationModel::kExact); });
  std::cout << "Roger (0.1, 0.3, 0.8) fit error of S_LE " << leading_edge << ", of S "
            << mid_chord << "\n";
  EXPECT_LT(leading_edge, 0.035);
  EXPECT_GT(mid_chord, 0.15);
}

TEST(FitRoger, GustColumnSharesTheLagsAndLeavesThePlantsCoefficients) {
  // Each element is fitted on its own, so the gust column only adds columns.
  RogerOptions options;
  options.lags = {0.1, 0.3, 0.8};
  const RogerFit plant = FitRoger(HodgesPierceTable(false), options);
  const RogerFit dut = FitRoger(HodgesPierceTable(true), options);
  ASSERT_EQ(dut.coefficients.size(), plant.coefficients.size());
  for (std::size_t m = 0; m < dut.coefficients.size(); ++m) {
    ASSERT_EQ(dut.coefficients[m].cols(), 3);
    EXPECT_LT((dut.coefficients[m].leftCols(2) - plant.coefficients[m]).norm(),
              kRoundOffFitTol * plant.coefficients[m].norm())
        << "A" << m;
  }
  // The gust column's own error: S_LE's fit error (above) in every row.
  EXPECT_LT(dut.errors.max_relative_to_element.col(2).maxCoeff(), 0.035);
}

TEST(FitPade, GustColumnTakesThePlantsCommonDenominator) {
  // The denominator is averaged over the plant's elements only: bit for bit the gust-free
  // one (TS-HP: 1 + 15.2861 p + 40.5445 p^2), so the gust changes no flutter result.
  const PadeFit plant = FitPade(HodgesPierceTable(false), PadeOptions{});
  const PadeFit dut = FitPade(HodgesPierceTable(true), PadeOptions{});
  EXPECT_EQ(dut.denominator, plant.denominator);
  for (std::size_t m = 0; m < dut.numerator.size(); ++m) {
    EXPECT_LT((dut.numerator[m].leftCols(2) - plant.numerator[m]).norm(),
              kRoundOffFitTol * plant.numerator[m].norm())
        << "N" << m;
  }
  std::cout << "TS-HP Pade N4/D2 gust column fit error (own element) "
            << dut.errors.max_relative_to_element.col(2).transpose() << "\n";
  // Measured 0.048 in both rows (one column shape times S_LE): larger than Roger's 0.031,
  // because the denominator is the plant's, not one chosen for S_LE.
  EXPECT_LT(dut.errors.max_relative_to_element.col(2).maxCoeff(), 0.05);
}

TEST(FitPade, RejectsMoreGustColumnsThanTheTableSpares) {
  AeroTable table = HodgesPierceTable(true);
  table.num_gust_columns = 2;  // 3 columns for 2 rows: one would be left for the plant
  const std::string expected =
      "gust columns leave 1 of its 3 columns for the plant; expected 0 <= gust columns and at "
      "least one plant column per row (2)";
  EXPECT_EQ(MessageOf([&] { FitPade(table, PadeOptions{}); }),
            "Pade fit: the table's 2 " + expected);
  RogerOptions options;
  options.lags = {0.1};
  EXPECT_EQ(MessageOf([&] { FitRoger(table, options); }), "Roger fit: the table's 2 " + expected);
  table.num_gust_columns = -1;
  EXPECT_THROW(FitRoger(table, options), std::invalid_argument);
}

TEST(ComputeFitErrors, ReportsKnownErrorsPerElement) {
  // Table Q = [[1, 0], [2 p, 0]] against a fit off by 0.1 in element (0, 0) at every k and
  // exact elsewhere; Q(0,1) is zero throughout and fitted exactly.
  const AeroTable table = TableOf(
      [](Complex p) {
        Eigen::MatrixXcd q = Eigen::MatrixXcd::Zero(2, 2);
        q(0, 0) = 1.0;
        q(1, 0) = 2.0 * p;
        return q;
      },
      {0.0, 0.5, 1.0});
  const RationalFunction fit = [&](Complex p) {
    Eigen::MatrixXcd q = table.matrices[0];
    q(0, 0) = 1.1;
    q(1, 0) = 2.0 * p;
    return q;
  };
  const FitErrors dut = ComputeFitErrors(table, fit, 0.0, 1.0);
  EXPECT_NEAR(dut.max_relative_to_element(0, 0), 0.1, 1e-15);
  EXPECT_NEAR(dut.rms_relative_to_element(0, 0), 0.1, 1e-15);
  EXPECT_EQ(dut.max_relative_to_element(1, 0), 0.0);
  EXPECT_EQ(dut.max_relative_to_element(0, 1), 0.0);  // 0 / 0 counts as exact
  // max_k ||Q||_2 = ||[[1, 0], [2i, 0]]||_2 = sqrt(5).
  EXPECT_NEAR(dut.max_relative_to_norm(0, 0), 0.1 / std::sqrt(5.0), 1e-15);
  EXPECT_NEAR(dut.worst_relative_to_norm(), 0.1 / std::sqrt(5.0), 1e-15);
}

}  // namespace
}  // namespace adam
