// Gust responses of the Hodges & Pierce section (BENCHMARKS.md case TS-HP, b = 1 m,
// rho = 1.225 kg/m^3, omega_alpha = 100 rad/s, flutter at 218.4 m/s) with the section's Sears
// gust column (models/typical_section.h), fitted and built into adam's state space and
// simulated by CVODE, against an independent time-domain model written here: Theodorsen's
// noncirculatory terms, Wagner's function for the motion-induced circulatory lift and Kussner's
// function for the gust, both in R.T. Jones's form and both as augmented states of their
// Duhamel integrals, integrated by a fixed-step RK4. References for the numbers:
// ../shared/BENCHMARKS.md, "Theodorsen aerodynamics" and "Gusts and turbulence":
//   Wagner  phi(s) = 1 - 0.165 e^(-0.0455 s) - 0.335 e^(-0.3 s),
//   Kussner psi(s) = 1 - 0.5 e^(-0.13 s) - 0.5 e^(-s),   s = U t / b.
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "engine/simulator.h"
#include "models/aeroelastic_state_space.h"
#include "models/fitting.h"
#include "models/typical_section.h"
#include "tests/models/benchmark_sections.h"

namespace adam {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

// Jones's exponentials: Wagner (motion) and Kussner (gust), amplitudes and rates per semichord.
constexpr std::array<double, 2> kWagnerAmplitudes = {0.165, 0.335};
constexpr std::array<double, 2> kWagnerRates = {0.0455, 0.3};
constexpr std::array<double, 2> kKussnerAmplitudes = {0.5, 0.5};
constexpr std::array<double, 2> kKussnerRates = {0.13, 1.0};

constexpr double kVelocity = 150.0;         // [m/s], 0.69 of the flutter speed
constexpr double kGustAngle = 0.01;         // U_ds / U [rad]
constexpr double kGradientLength = 10.0;    // H [m] = 10 semichords
constexpr double kFinalTime = 0.6;          // [s]: 90 semichords, 9.5 pitch periods
constexpr double kOutputStep = 1e-3;        // [s]
constexpr int kRk4StepsPerOutput = 50;      // RK4 step 2e-5 s: |lambda| dt < 0.004

// 1-cosine gust at the leading edge, as the gust angle w_g / U and its time derivatives:
// w(x) = (U_ds / 2)(1 - cos(pi x / H)) for 0 <= x = U t <= 2H (BENCHMARKS.md).
struct OneMinusCosineGust {
  double Angle(double t) const {
    return Inside(t) ? 0.5 * kGustAngle * (1.0 - std::cos(Phase(t))) : 0.0;
  }
  double Rate(double t) const {
    return Inside(t) ? 0.5 * kGustAngle * Omega() * std::sin(Phase(t)) : 0.0;
  }
  double Acceleration(double t) const {
    return Inside(t) ? 0.5 * kGustAngle * Omega() * Omega() * std::cos(Phase(t)) : 0.0;
  }
  double Omega() const { return kPi * kVelocity / kGradientLength; }
  double Phase(double t) const { return Omega() * t; }
  bool Inside(double t) const { return t >= 0.0 && t <= 2.0 * kGradientLength / kVelocity; }
};

// The independent model: x = [h/b, alpha, (h/b)', alpha', z1, z2, y1, y2] with the Wagner
// states z_i' = Q - (U/b) eps_i z_i driven by the 3/4-chord downwash
// Q = U alpha + h' + b (1/2 - a) alpha', and the Kussner states y_i' = w_g - (U/b) d_i y_i;
// the circulatory lift is 2 pi rho U b (Q_eff + W_eff) with
// Q_eff = (1 - sum A_i) Q + (U/b) sum A_i eps_i z_i (transfer 1 - sum A_i p/(p + eps_i)),
// W_eff likewise with the Kussner constants.
class IndicialSection {
 public:
  explicit IndicialSection(const TypicalSectionParameters& s) : s_(s) {
    const double b = s.semichord, rho = test_cases::kBenchmarkDensity;
    const double m = s.mass_ratio * kPi * s.reference_density * b * b;
    Eigen::Matrix2d structural_mass, noncirculatory_mass;
    structural_mass << 1.0, s.x_alpha, s.x_alpha, s.r_alpha_squared;
    noncirculatory_mass << 1.0, -s.a, -s.a, 0.125 + s.a * s.a;
    mass_lu_ = (m * b * b * structural_mass + kPi * rho * std::pow(b, 4) * noncirculatory_mass)
                   .partialPivLu();
    stiffness_ = m * b * b *
                 Eigen::Vector2d(s.omega_h * s.omega_h,
                                 s.r_alpha_squared * s.omega_alpha * s.omega_alpha)
                     .asDiagonal();
  }

  using State = Eigen::Matrix<double, 8, 1>;

  State Derivative(double t, const State& x) const {
    const double b = s_.semichord, rho = test_cases::kBenchmarkDensity, u = kVelocity, a = s_.a;
    const double downwash = u * x(1) + b * x(2) + b * (0.5 - a) * x(3);
    const double gust = u * gust_.Angle(t);
    double q_eff = downwash, w_eff = gust;
    State dx;
    for (int i = 0; i < 2; ++i) {
      q_eff += kWagnerAmplitudes[i] * (kWagnerRates[i] * (u / b) * x(4 + i) - downwash);
      w_eff += kKussnerAmplitudes[i] * (kKussnerRates[i] * (u / b) * x(6 + i) - gust);
      dx(4 + i) = downwash - (u / b) * kWagnerRates[i] * x(4 + i);
      dx(6 + i) = gust - (u / b) * kKussnerRates[i] * x(6 + i);
    }
    const double lift = 2.0 * kPi * rho * u * b * (q_eff + w_eff);
    // Generalized forces of h/b (-b L) and alpha, less the noncirculatory mass terms.
    const Eigen::Vector2d force(-kPi * rho * std::pow(b, 3) * u * x(3) - b * lift,
                                -kPi * rho * std::pow(b, 3) * u * (0.5 - a) * x(3) +
                                    b * (a + 0.5) * lift);
    dx.head(2) = x.segment(2, 2);
    dx.segment(2, 2) = mass_lu_.solve(force - stiffness_ * x.head(2));
    return dx;
  }

  // {h/b, alpha} at t = j * kOutputStep, j = 0 .. num_outputs - 1, from rest.
  Eigen::MatrixXd Simulate(int num_outputs) const {
    Eigen::MatrixXd history(num_outputs, 2);
    State x = State::Zero();
    const double dt = kOutputStep / kRk4StepsPerOutput;
    history.row(0) = x.head(2).transpose();
    for (int j = 1; j < num_outputs; ++j) {
      for (int n = 0; n < kRk4StepsPerOutput; ++n) {
        const double t = (j - 1) * kOutputStep + n * dt;
        const State k1 = Derivative(t, x);
        const State k2 = Derivative(t + 0.5 * dt, x + 0.5 * dt * k1);
        const State k3 = Derivative(t + 0.5 * dt, x + 0.5 * dt * k2);
        const State k4 = Derivative(t + dt, x + dt * k3);
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      }
      history.row(j) = x.head(2).transpose();
    }
    return history;
  }

 private:
  TypicalSectionParameters s_;
  OneMinusCosineGust gust_;
  Eigen::PartialPivLU<Eigen::Matrix2d> mass_lu_;
  Eigen::Matrix2d stiffness_;
};

class CoordinateSink : public OutputSink {
 public:
  void Append(double, const Eigen::VectorXd&, const Eigen::VectorXd& y) override {
    rows_.push_back(y.head(2));
  }
  Eigen::MatrixXd History() const {
    Eigen::MatrixXd m(rows_.size(), 2);
    for (std::size_t i = 0; i < rows_.size(); ++i) m.row(i) = rows_[i].transpose();
    return m;
  }

 private:
  std::vector<Eigen::VectorXd> rows_;
};

int InputIndex(const StateSpace& ss, const std::string& name) {
  const auto it = std::find(ss.input_names.begin(), ss.input_names.end(), name);
  EXPECT_NE(it, ss.input_names.end()) << name;
  return static_cast<int>(it - ss.input_names.begin());
}

// {h/b, alpha} of adam's Roger state space (CVODE) for the 1-cosine gust at the leading edge.
Eigen::MatrixXd SimulateRoger(const AeroelasticPlant& plant, const std::vector<double>& lags) {
  RogerOptions options;
  options.lags = lags;
  const RogerFit fit = FitRoger(plant.tables[0], options);
  const StateSpace ss = BuildRogerStateSpace(plant.structure, plant.reference, fit,
                                             {test_cases::kBenchmarkDensity, kVelocity});
  const int angle = InputIndex(ss, "gust:wg"), rate = InputIndex(ss, "gustdot:wg"),
            acceleration = InputIndex(ss, "gustddot:wg");
  const OneMinusCosineGust gust;
  const InputFunction input = [&](double t) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(ss.num_inputs());
    u(angle) = gust.Angle(t);
    u(rate) = gust.Rate(t);
    u(acceleration) = gust.Acceleration(t);
    return u;
  };
  SimulationOptions sim;
  sim.t_final = kFinalTime;
  sim.output_step = kOutputStep;
  sim.rtol = 1e-10;
  sim.atol = 1e-14;
  CoordinateSink sink;
  SimulateLti(ss, Eigen::VectorXd::Zero(ss.num_states()), input, sim, sink);
  return sink.History();
}

// max_t |a - b| / max_t |b| per coordinate (h/b, alpha).
Eigen::Vector2d RelativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  EXPECT_EQ(a.rows(), b.rows());
  const Eigen::Index rows = std::min(a.rows(), b.rows());
  return ((a.topRows(rows) - b.topRows(rows)).cwiseAbs().colwise().maxCoeff().array() /
          b.topRows(rows).cwiseAbs().colwise().maxCoeff().array())
      .matrix()
      .transpose();
}

AeroelasticPlant SectionWithGust(CirculationModel circulation) {
  TypicalSectionParameters s = test_cases::HodgesPierceSection(circulation);
  s.gust = true;
  return MakeTypicalSection(s, test_cases::BenchmarkFitFrequencies());
}

int NumOutputs() { return static_cast<int>(std::lround(kFinalTime / kOutputStep)) + 1; }

TEST(GustResponse, KussnerColumnReproducesTheIndicialModelExactly) {
  // The machinery alone: with Jones's C(k) in the plant columns and Jones's Kussner transfer
  // psi(p) = 1 - 0.5 p/(p + 0.13) - 0.5 p/(p + 1) in the gust column (times the steady pitch
  // column), Roger with the lags {0.0455, 0.3, 0.13, 1} represents both exactly, so adam's model
  // is the indicial model: they differ by integration error only (CVODE rtol 1e-10, RK4 with
  // |lambda| dt < 0.004), far below the 1e-6 allowed here.
  AeroelasticPlant plant = SectionWithGust(CirculationModel::kJones);
  AeroTable& table = plant.tables[0];
  const Eigen::VectorXcd steady_pitch = table.matrices[0].col(1);
  for (int i = 0; i < table.num_frequencies(); ++i) {
    const Complex p(0.0, table.reduced_frequencies[i]);
    Complex kussner = 1.0;
    for (int j = 0; j < 2; ++j) kussner -= kKussnerAmplitudes[j] * p / (p + kKussnerRates[j]);
    table.matrices[i].col(2) = kussner * steady_pitch;
  }
  const Eigen::MatrixXd dut = SimulateRoger(plant, {0.0455, 0.3, 0.13, 1.0});
  const Eigen::MatrixXd reference =
      IndicialSection(test_cases::HodgesPierceSection(CirculationModel::kJones))
          .Simulate(NumOutputs());
  const Eigen::Vector2d difference = RelativeDifference(dut, reference);
  std::cout << "Kussner-column gust response vs indicial model: relative difference h/b "
            << difference(0) << ", alpha " << difference(1) << "\n";
  constexpr double kIntegrationTol = 1e-6;
  EXPECT_LT(difference.maxCoeff(), kIntegrationTol);
  // A response, not a pair of zeros: the pitch peak is 0.0032 rad for the 0.01 rad gust.
  EXPECT_GT(reference.col(1).cwiseAbs().maxCoeff(), 0.2 * kGustAngle);
}

struct SearsCase {
  const char* name;
  CirculationModel circulation;
  std::vector<double> lags;
  double tolerance;  // max |adam - indicial| / max |indicial|, per coordinate
};

class SearsGustResponseTest : public ::testing::TestWithParam<SearsCase> {};

TEST_P(SearsGustResponseTest, FollowsTheWagnerKussnerModel) {
  // The section's own gust column (Sears, S_LE) against the indicial model. They differ by
  // design, not by error: Jones's Kussner form is 0.047 from S_LE on k <= 0.5 (this gust's
  // content lies below k = pi b / H = 0.31, the pitch mode near k = 0.5), the Roger fit of
  // S_LE is 0.03 from it, and with exact Theodorsen plant columns Jones's C(k) differs by up to
  // 0.0145 as well (TheodorsenFunction tests). The forcing's transfer thus differs by up to
  // 0.047 + 0.03 of its steady value: 6 % of the response's peak is allowed (measured: Jones
  // C 4.5 % in h/b, 2.9 % in alpha; exact C 2.9 % and 3.6 %).
  const SearsCase& c = GetParam();
  const Eigen::MatrixXd dut = SimulateRoger(SectionWithGust(c.circulation), c.lags);
  const Eigen::MatrixXd reference =
      IndicialSection(test_cases::HodgesPierceSection(CirculationModel::kJones))
          .Simulate(NumOutputs());
  const Eigen::Vector2d difference = RelativeDifference(dut, reference);
  std::cout << c.name << ": Sears gust response vs Wagner/Kussner model: relative difference "
            << "h/b " << difference(0) << ", alpha " << difference(1) << "\n";
  EXPECT_LT(difference.maxCoeff(), c.tolerance);
}

INSTANTIATE_TEST_SUITE_P(
    SearsColumn, SearsGustResponseTest,
    ::testing::Values(
        // Jones's C(k) fitted exactly with Jones's lags: only Sears vs Kussner differ.
        SearsCase{"Jones C, lags 0.0455 0.3", CirculationModel::kJones, {0.0455, 0.3}, 0.06},
        // The benchmark fit: exact C(k), lags 0.1, 0.3, 0.8.
        SearsCase{"exact C, lags 0.1 0.3 0.8", CirculationModel::kExact, {0.1, 0.3, 0.8},
                  0.06}),
    [](const ::testing::TestParamInfo<SearsCase>& info) {
      return info.param.circulation == CirculationModel::kJones ? std::string("JonesLags")
                                                                : std::string("BenchmarkLags");
    });

TEST(GustResponse, RestrainedSectionFittedIndicialLiftFollowsKussner) {
  // No motion: the lift per unit gust angle of the fitted gust column for a sharp-edged gust
  // reaching the leading edge at s = 0 is, for s > 0,
  //   -(A0 + sum_j A_{j+2} e^(-beta_j s))_{h/b, wg} / (4 pi)   [in units of 2 pi rho U b w0]
  // (A1 and A2 add an impulse and its derivative at s = 0 only). Against Jones's psi(s):
  // from s = 2 on they agree to 0.012 (measured 0.009: the long tail's lags 0.1 vs 0.13); at
  // s = 0+ the fit jumps to 0.18, the high-frequency limit of its strictly proper part, where
  // psi (and the exact Kussner function, ~ sqrt(s)) start from zero: a rational function of
  // three lags cannot follow the k^(-1/2) decay of S_LE beyond the fitted k <= 3.
  RogerOptions options;
  options.lags = {0.1, 0.3, 0.8};
  const RogerFit fit = FitRoger(SectionWithGust(CirculationModel::kExact).tables[0], options);
  auto fitted = [&fit](double s) {
    double lift = fit.coefficients[0](0, 2);
    for (std::size_t j = 0; j < fit.lags.size(); ++j) {
      lift += fit.coefficients[j + 3](0, 2) * std::exp(-fit.lags[j] * s);
    }
    return -lift / (4.0 * kPi);
  };
  EXPECT_NEAR(fitted(1e3), 1.0, 1e-12);  // A0 = Q(0): the steady lift slope
  double worst = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const double s = 2.0 + 0.1 * i;
    worst = std::max(worst, std::abs(fitted(s) - KussnerFunction(s)));
  }
  std::cout << "restrained section: fitted indicial gust lift vs Kussner (Jones) for s >= 2: "
            << worst << "; at s = 0+: " << fitted(0.0) << " vs 0; impulse terms A1 "
            << -fit.coefficients[1](0, 2) / (4.0 * kPi) << ", A2 "
            << -fit.coefficients[2](0, 2) / (4.0 * kPi) << "\n";
  EXPECT_LT(worst, 0.012);
  EXPECT_NEAR(fitted(0.0), 0.18, 0.01);
  EXPECT_LT(std::abs(fit.coefficients[1](0, 2)) + std::abs(fit.coefficients[2](0, 2)),
            0.03 * 4.0 * kPi);
}

}  // namespace
}  // namespace adam
