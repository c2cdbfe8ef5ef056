#include "engine/nonlinear_simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "engine/errors.h"
#include "engine/limit_cycle.h"
#include "tests/engine/recording_sink.h"
#include "tests/error_message.h"

namespace adam {
namespace {

using testing::Contains;
using testing::MessageOf;

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();
// The global-error allowance of tests/engine/simulator_test.cc: 20 times CVODE's local bound
// rtol |x| + atol (BDF's propagated error over a few cycles stays a modest multiple of it).
constexpr double kGlobalErrorFactor = 20.0;

// CVODE's root tolerance 100 eps (|t| + |h|), with h at most the run's span.
double RootTolerance(double t, double span) { return 100.0 * kEps * (std::abs(t) + span); }

using test_support::Recording;

// A NonlinearSystem with the given linear part and zero element matrices of the right sizes.
NonlinearSystem WithElements(StateSpace linear, std::vector<NonlinearElement> elements) {
  NonlinearSystem s;
  const Eigen::Index ne = static_cast<Eigen::Index>(elements.size());
  s.Bn = Eigen::MatrixXd::Zero(linear.num_states(), ne);
  s.Dn = Eigen::MatrixXd::Zero(linear.num_outputs(), ne);
  s.Cz = Eigen::MatrixXd::Zero(ne, linear.num_states());
  s.Dz = Eigen::MatrixXd::Zero(ne, linear.num_inputs());
  s.linear = std::move(linear);
  s.elements = std::move(elements);
  return s;
}

StateSpace Linear(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D) {
  StateSpace s;
  s.A = std::move(A);
  s.B = std::move(B);
  s.C = std::move(C);
  s.D = std::move(D);
  return s;
}

SimulationOptions Options(double t_final, double output_step) {
  SimulationOptions options;
  options.t_final = t_final;
  options.output_step = output_step;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  return options;
}

TEST(PiecewiseLinear, SaturationDeadbandAndFreeplayHaveTheirShapes) {
  const PiecewiseLinear sat = Saturation("s", -1.0, 2.0).shape;
  EXPECT_EQ(sat(-5.0), -1.0);
  EXPECT_EQ(sat(0.5), 0.5);
  EXPECT_EQ(sat(3.0), 2.0);
  const PiecewiseLinear dead = Deadband("d", 0.5, 3.0).shape;
  EXPECT_EQ(dead(0.2), 0.0);
  EXPECT_EQ(dead(2.0), 3.0 * 1.5);
  EXPECT_EQ(dead(-2.0), -3.0 * 1.5);
  const NonlinearElement play = Freeplay("hinge", 0.5, 3.0);
  EXPECT_EQ(play.shape(2.0), dead(2.0));  // one implementation: a deadband with a stiffness
  EXPECT_FALSE(play.is_rate_limit());
  const NonlinearElement rate = RateLimit("act", 4.0, 10.0);
  EXPECT_TRUE(rate.is_rate_limit());
  EXPECT_EQ(rate.shape(100.0), 4.0);  // the rate signal saturates at +-R
  EXPECT_EQ(rate.shape(-100.0), -4.0);
}

// tau dy/dt = sat(u) - y with u = a t: the element switches when a t reaches the limit,
// t_s = hi / a, a function of u alone, so CVODE places it to its root tolerance. Before,
// y = a (t - tau) + a tau e^{-t/tau}; after, y = hi + (y(t_s) - hi) e^{-(t - t_s)/tau}.
TEST(NonlinearSimulator, SaturatedLagSwitchesWhereTheRampMeetsTheLimit) {
  const double tau = 0.5, slope = 2.0, lo = -1.0, hi = 0.6, t_switch = hi / slope;
  NonlinearSystem s =
      WithElements(Linear(Eigen::MatrixXd::Constant(1, 1, -1.0 / tau), Eigen::MatrixXd::Zero(1, 1),
                          Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Zero(1, 1)),
                   {Saturation("limit", lo, hi)});
  s.Bn(0, 0) = 1.0 / tau;
  s.Dz(0, 0) = 1.0;
  const SimulationOptions options = Options(2.0, 0.01);
  NonlinearSimulator dut(s, options);
  Recording rec;
  const NonlinearStatistics stats = dut.Run(
      Eigen::VectorXd::Zero(1), [&](double t) { return Eigen::VectorXd::Constant(1, slope * t); },
      rec);
  ASSERT_EQ(stats.initial_pieces, std::vector<int>{0});
  ASSERT_EQ(stats.switches.size(), 1u);
  EXPECT_EQ(stats.switches[0].element, 0);
  EXPECT_EQ(stats.switches[0].piece, 1);
  EXPECT_NEAR(stats.switches[0].t_s, t_switch, RootTolerance(t_switch, options.t_final));
  EXPECT_EQ(stats.solver.root_events, 1);
  EXPECT_EQ(stats.solver.regimes, 2);

  const auto exact = [&](double t) {
    const auto before = [&](double time) {
      return slope * (time - tau) + slope * tau * std::exp(-time / tau);
    };
    if (t <= t_switch) return before(t);
    return hi + (before(t_switch) - hi) * std::exp(-(t - t_switch) / tau);
  };
  const double bound = kGlobalErrorFactor * (options.rtol * hi + options.atol);
  ASSERT_EQ(rec.t.size(), 201u);
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    const double t = rec.t[k];
    EXPECT_NEAR(rec.y[k][0], exact(t), bound) << "t = " << t;
    // [y; n]: the element's output is sat(u) exactly (u itself, or the limit as an offset).
    EXPECT_NEAR(rec.y[k][1], std::clamp(slope * t, lo, hi), 4 * kEps) << "t = " << t;
  }
}

// A first-order actuator of bandwidth K whose rate is limited to R, commanded a step U at t = 0
// from r = 0: K U > R, so r = R t until K (U - r) = R, i.e. t_s = U / R - 1 / K; then
// r = U - (R / K) e^{-K (t - t_s)}. The ramp is integrated exactly by BDF, so the switch is
// placed to the root tolerance (plus the ramp's round-off over d(K (U - r))/dt = K R).
TEST(NonlinearSimulator, RateLimitedActuatorRampsUntilItMeetsTheExponential) {
  const double U = 2.0, R = 1.5, K = 4.0, t_switch = U / R - 1.0 / K;
  NonlinearSystem s = WithElements(Linear(Eigen::MatrixXd::Zero(0, 0), Eigen::MatrixXd::Zero(0, 1),
                                          Eigen::MatrixXd::Zero(0, 0), Eigen::MatrixXd::Zero(0, 1)),
                                   {RateLimit("actuator", R, K)});
  s.Dz(0, 0) = 1.0;
  const SimulationOptions options = Options(3.0, 0.01);
  NonlinearSimulator dut(s, options);
  ASSERT_EQ(dut.system().num_states(), 1);
  Recording rec;
  const NonlinearStatistics stats = dut.Run(
      Eigen::VectorXd::Zero(1), [&](double) { return Eigen::VectorXd::Constant(1, U); }, rec);
  ASSERT_EQ(stats.initial_pieces, std::vector<int>{1});  // the rate saturated at +R
  ASSERT_EQ(stats.switches.size(), 1u);
  EXPECT_EQ(stats.switches[0].piece, 0);
  EXPECT_NEAR(stats.switches[0].t_s, t_switch,
              RootTolerance(t_switch, options.t_final) + 100 * kEps * U / R);
  const double bound = kGlobalErrorFactor * (options.rtol * U + options.atol);
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    const double t = rec.t[k];
    const double r = t <= t_switch ? R * t : U - (R / K) * std::exp(-K * (t - t_switch));
    EXPECT_NEAR(rec.x[k][0], r, bound) << "t = " << t;
    EXPECT_EQ(rec.y[k][0], rec.x[k][0]);  // n = r
  }
}

// Unit mass on a hinge spring of stiffness w^2 with freeplay +-g, released from q = A at rest:
// a half sine of the spring outside the gap (duration pi / w each), then free flight across the
// gap at |v| = (A - g) w (duration 2 g / ((A - g) w) each); the switches come at
//   t_1 = pi / (2 w), then alternately + 2 g / ((A - g) w) and + pi / w,
// and the period is T = 2 pi / w + 4 g / ((A - g) w), at constant amplitude A.
TEST(NonlinearSimulator, FreeplayOscillatorSwitchesAtTheClosedFormInstants) {
  const double w = 2 * kPi, gap = 0.1, A = 0.5;
  NonlinearSystem s =
      WithElements(Linear(Eigen::Matrix2d{{0.0, 1.0}, {0.0, 0.0}}, Eigen::MatrixXd::Zero(2, 0),
                          Eigen::RowVector2d(1.0, 0.0), Eigen::MatrixXd::Zero(1, 0)),
                   {Freeplay("hinge", gap, w * w)});
  s.Bn(1, 0) = -1.0;
  s.Cz(0, 0) = 1.0;
  const SimulationOptions options = Options(20.0, 1e-3);
  NonlinearSimulator dut(s, options);
  Recording rec;
  const NonlinearStatistics stats = dut.Run(Eigen::Vector2d(A, 0.0), nullptr, rec);

  const double arc = kPi / w, flight = 2 * gap / ((A - gap) * w);
  const double period = 2 * arc + 2 * flight;
  ASSERT_EQ(stats.initial_pieces, std::vector<int>{1});
  std::vector<double> expected = {arc / 2};
  for (;;) {
    const bool in_flight = expected.size() % 2 == 1;  // next: the end of the free flight
    const double next = expected.back() + (in_flight ? flight : arc);
    if (next >= options.t_final) break;
    expected.push_back(next);
  }
  ASSERT_EQ(stats.switches.size(), expected.size());
  // Undamped, BDF's own dissipation is what accumulates: each half cycle loses a relative
  // amplitude delta of order (steps per half cycle) rtol (measured: 38 rtol; allowed: 100), so
  // the m-th free flight is longer by about flight delta m and the switch times drift by
  // flight delta m (m + 1) / 2 after m flights, on top of the root tolerance and the state
  // error bound (as in the continuous tests) over the crossing speed (A - g) w.
  const double delta = 100 * options.rtol;
  const double crossing_error =
      kGlobalErrorFactor * (options.rtol * A + options.atol) / ((A - gap) * w);
  const int pieces[4] = {0, -1, 0, 1};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const double flights = static_cast<double>((i + 1) / 2);
    EXPECT_NEAR(stats.switches[i].t_s, expected[i],
                RootTolerance(expected[i], options.t_final) + crossing_error +
                    flight * delta * flights * (flights + 1) / 2)
        << "switch " << i;
    EXPECT_EQ(stats.switches[i].piece, pieces[i % 4]) << "switch " << i;
  }

  // The record, measured without a model: the amplitude A and the period T, up to the same
  // dissipation over the run's half cycles (the level crossings fall in free flight, where q is
  // linear in t and interpolated exactly; the peaks on sines sampled at w dt = 0.006 are good to
  // A (w dt)^4 / 16 = 5e-11).
  const double half_cycles = 2 * options.t_final / period;
  const OscillationAssessment cycle =
      AssessOscillation(rec.Column(rec.y, 0), options.output_step, {0.5, 4, 1e-6, 0.0});
  EXPECT_EQ(cycle.kind, OscillationKind::kLimitCycle) << cycle.Describe();
  EXPECT_NEAR(cycle.amplitude, A, A * delta * half_cycles) << cycle.Describe();
  EXPECT_NEAR(cycle.period_s, period, 2 * flight * delta * half_cycles) << cycle.Describe();
  EXPECT_NEAR(cycle.level, 0.0, 1e-8);
}

// Released exactly on the freeplay's upper breakpoint q = g: the piece is the side q moves to
// (dq/dt = v), and at rest on it the element stays between (the spring force is zero there on
// both sides, so either choice is the same motion).
TEST(NonlinearSimulator, StateStartingOnABreakpointTakesTheSideItMovesTo) {
  const double w = 2 * kPi, gap = 0.1;
  NonlinearSystem s = WithElements(
      Linear(Eigen::Matrix2d{{0.0, 1.0}, {0.0, 0.0}}, Eigen::MatrixXd::Zero(2, 0),
             Eigen::RowVector2d(1.0, 0.0), Eigen::MatrixXd::Zero(1, 0)),
      {Freeplay("hinge", gap, w * w)});
  s.Bn(1, 0) = -1.0;
  s.Cz(0, 0) = 1.0;
  NonlinearSimulator dut(s, Options(0.1, 0.01));
  Recording rec;
  EXPECT_EQ(dut.Run(Eigen::Vector2d(gap, 0.5), nullptr, rec).initial_pieces, std::vector<int>{1});
  EXPECT_EQ(dut.Run(Eigen::Vector2d(gap, -0.5), nullptr, rec).initial_pieces, std::vector<int>{0});
  const NonlinearStatistics rest = dut.Run(Eigen::Vector2d(gap, 0.0), nullptr, rec);
  EXPECT_EQ(rest.initial_pieces, std::vector<int>{0});
  EXPECT_TRUE(rest.switches.empty());
  EXPECT_EQ(rec.x.back(), Eigen::Vector2d(gap, 0.0));   // an equilibrium
}

// ---- A self-excited oscillator held by a saturation, against its exact periodic orbit ---------
//
//   q'' + c q' + w^2 q = (F / v0) sat_{v0}(q'):
// for |q'| < v0 the damping c - F / v0 is negative (the motion grows); beyond, the force is the
// constant F, so the energy fed in per cycle grows like the amplitude but the dissipation like
// its square: a stable limit cycle. It is symmetric under (q, v) -> (-q, -v), so the orbit
// through (-X, 0) reaches (X, 0) after half a period; on each piece the flow is affine and
// exact (a matrix exponential), the crossings of v = v0 found by bisection on it, and X by
// bisection on X' (X) - X.
struct SaturatedDamper {
  double w = 2 * kPi, c = 0.2, F = 0.06, v0 = 0.1;

  // d/dt [q; v; 1] on a piece: saturated (+1 or -1) or linear (0).
  Eigen::Matrix3d Generator(int piece) const {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    M(0, 1) = 1.0;
    M(1, 0) = -w * w;
    M(1, 1) = piece == 0 ? F / v0 - c : -c;
    M(1, 2) = piece * F;
    return M;
  }
  Eigen::Vector3d Flow(int piece, const Eigen::Vector3d& s, double t) const {
    return (Generator(piece) * t).exp() * s;
  }
  // The first t > 0 with v(t) = level, crossing in `direction`, on the piece's flow.
  double Crossing(int piece, const Eigen::Vector3d& s, double level, int direction) const {
    const double step = 1e-3;
    double lo = 0.0;
    for (;;) {
      const double hi = lo + step;
      if (direction * (Flow(piece, s, hi)[1] - level) >= 0.0) {
        double a = lo, b = hi;
        for (int i = 0; i < 200 && b - a > 1e-15; ++i) {
          const double m = 0.5 * (a + b);
          (direction * (Flow(piece, s, m)[1] - level) >= 0.0 ? b : a) = m;
        }
        return 0.5 * (a + b);
      }
      lo = hi;
    }
  }
  // From (-X, 0): linear until v = v0 (rising), saturated until v = v0 (falling), linear until
  // v = 0. Returns the state there; *half_period the time taken.
  Eigen::Vector3d HalfOrbit(double X, double* half_period) const {
    Eigen::Vector3d s(-X, 0.0, 1.0);
    const double t1 = Crossing(0, s, v0, 1);
    s = Flow(0, s, t1);
    s[1] = v0;
    const double t2 = Crossing(1, s, v0, -1);
    s = Flow(1, s, t2);
    s[1] = v0;
    const double t3 = Crossing(0, s, 0.0, -1);
    s = Flow(0, s, t3);
    *half_period = t1 + t2 + t3;
    return s;
  }
  double Amplitude(double* period) const {
    double a = 0.04, b = 0.2, half = 0.0;  // X' > X at a (growing), < at b (decaying)
    for (int i = 0; i < 200 && b - a > 1e-14; ++i) {
      const double m = 0.5 * (a + b);
      (HalfOrbit(m, &half)[0] > m ? a : b) = m;
    }
    const double X = 0.5 * (a + b);
    HalfOrbit(X, &half);
    *period = 2 * half;
    return X;
  }
};

TEST(NonlinearSimulator, SaturatedNegativeDampingSettlesOnTheExactLimitCycle) {
  const SaturatedDamper p;
  double exact_period = 0.0;
  const double exact_amplitude = p.Amplitude(&exact_period);

  NonlinearSystem s = WithElements(
      Linear(Eigen::Matrix2d{{0.0, 1.0}, {-p.w * p.w, -p.c}}, Eigen::MatrixXd::Zero(2, 0),
             Eigen::RowVector2d(1.0, 0.0), Eigen::MatrixXd::Zero(1, 0)),
      {Saturation("damper", -p.v0, p.v0)});
  s.Bn(1, 0) = p.F / p.v0;
  s.Cz(0, 1) = 1.0;
  const SimulationOptions options = Options(300.0, 1e-3);
  NonlinearSimulator dut(s, options);
  Recording rec;
  // Started at a tenth of the amplitude: the record holds the growth and the settling (the
  // cycle attracts weakly: its amplitude spread over the last 50 cycles of 200 s is 4e-7).
  dut.Run(Eigen::Vector2d(0.1 * exact_amplitude, 0.0), nullptr, rec);
  const Eigen::VectorXd q = rec.Column(rec.y, 0);

  const OscillationAssessment settled =
      AssessOscillation(q, options.output_step, {0.25, 10, 1e-6, 0.0});
  EXPECT_EQ(settled.kind, OscillationKind::kLimitCycle) << settled.Describe();
  // BDF's error per cycle shifts the balance of energy fed in and dissipated, and a weakly
  // attracting cycle turns that into an amplitude bias proportional to rtol (measured: 6e-7,
  // 6e-8, 3e-9 relative at rtol 1e-9, 1e-10, 1e-11); the peak parabola adds 2e-9.
  EXPECT_NEAR(settled.amplitude, exact_amplitude, 2e-7 * exact_amplitude) << settled.Describe();
  EXPECT_NEAR(settled.period_s, exact_period, 2e-7 * exact_period) << settled.Describe();
  const OscillationAssessment start =
      AssessOscillation(q.head(8000), options.output_step, {1.0, 4, 1e-3, 0.0});
  EXPECT_NEAR(exact_period, 2 * kPi / p.w, 2e-4 * exact_period);
  EXPECT_EQ(start.kind, OscillationKind::kGrowing) << start.Describe();

  // The describing function of the saturation, N(V) = (2/pi)(asin(s) + s sqrt(1 - s^2)) with
  // s = v0 / V, balances the damping where (F / v0) N(V) = c; it ignores the harmonics of the
  // clipped force, which the oscillator (Q = w / c = 31) attenuates: measured 6.6e-5 below the
  // exact amplitude (and the exact period is 6.7e-5 longer than its 2 pi / w).
  double a = 1e-3, b = 1.0;  // s
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    const double N = 2 / kPi * (std::asin(m) + m * std::sqrt(1 - m * m));
    (p.F / p.v0 * N > p.c ? b : a) = m;
  }
  const double describing_amplitude = p.v0 / (0.5 * (a + b)) / p.w;
  EXPECT_NEAR(describing_amplitude, exact_amplitude, 2e-4 * exact_amplitude)
      << "describing function " << describing_amplitude << ", exact " << exact_amplitude;
}

// ---- Regime bookkeeping against a brute-force reference ----------------------------------------
//
// An oscillator (1.5 Hz, zeta 5 %) driven through a rate-limited actuator a (R = 2, K = 20) by
// u = 1.2 sin(2 pi t), with a hinge freeplay (gap 0.05) adding stiffness, and a sensor limit
// (+-0.3 on q + 0.1 q') seen only in the outputs. The reference integrates the nonlinear
// equations directly (the element functions evaluated at every stage, no regimes) with
// classical Runge-Kutta at a fixed step of 1e-5 s.
struct DrivenHinge {
  double w = 2 * kPi * 1.5, zeta = 0.05, R = 2.0, K = 20.0, gap = 0.05, hinge = 0.5 * w * w;
  double sensor = 0.3, sensor_rate_gain = 0.1;

  double Input(double t) const { return 1.2 * std::sin(2 * kPi * t); }
  // X = [q, v, a].
  Eigen::Vector3d Rate(double t, const Eigen::Vector3d& X) const {
    const PiecewiseLinear play = Freeplay("", gap, hinge).shape;
    return {X[1], -2 * zeta * w * X[1] - w * w * X[0] + w * w * X[2] - play(X[0]),
            std::clamp(K * (Input(t) - X[2]), -R, R)};
  }
  // The element inputs w of the three elements and their breakpoints.
  Eigen::Vector3d ElementInputs(double t, const Eigen::Vector3d& X) const {
    return {K * (Input(t) - X[2]), X[0], X[0] + sensor_rate_gain * X[1]};
  }
  Eigen::Vector3d Breakpoints() const { return {R, gap, sensor}; }  // symmetric: +-

  NonlinearSystem System() const {
    NonlinearSystem s = WithElements(
        Linear(Eigen::Matrix2d{{0.0, 1.0}, {-w * w, -2 * zeta * w}}, Eigen::MatrixXd::Zero(2, 1),
               Eigen::Matrix2d::Zero(), Eigen::MatrixXd::Zero(2, 1)),
        {RateLimit("actuator", R, K), Freeplay("hinge", gap, hinge),
         Saturation("sensor", -sensor, sensor)});
    s.linear.C(0, 0) = 1.0;  // y = [q; sensor]
    s.Bn(1, 0) = w * w;
    s.Bn(1, 1) = -1.0;
    s.Dn(1, 2) = 1.0;
    s.Dz(0, 0) = 1.0;
    s.Cz(1, 0) = 1.0;
    s.Cz(2, 0) = 1.0;
    s.Cz(2, 1) = sensor_rate_gain;
    return s;
  }
};

int PieceOf(double w, double breakpoint) { return w < -breakpoint ? -1 : (w > breakpoint ? 1 : 0); }

TEST(NonlinearSimulator, RegimeBookkeepingMatchesABruteForceFineStepReference) {
  const DrivenHinge p;
  const SimulationOptions options = Options(3.0, 0.01);
  NonlinearSimulator dut(p.System(), options);
  Recording rec;
  const NonlinearStatistics stats = dut.Run(
      Eigen::Vector3d(0.0, 0.0, 0.0),
      [&](double t) { return Eigen::VectorXd::Constant(1, p.Input(t)); }, rec);

  // Reference: RK4, recording each element's piece changes (time linearly interpolated).
  const double h = 1e-5;
  const int steps_per_output = 1000;
  std::vector<std::vector<double>> reference_switches(3);
  std::vector<std::vector<int>> reference_pieces(3);
  Eigen::Vector3d X = Eigen::Vector3d::Zero();
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    worst = std::max(worst, (rec.x[k] - X).cwiseAbs().maxCoeff());
    scale = std::max(scale, X.cwiseAbs().maxCoeff());
    for (int i = 0; i < steps_per_output && k + 1 < rec.t.size(); ++i) {
      const double t = rec.t[k] + i * h;
      const Eigen::Vector3d k1 = p.Rate(t, X), k2 = p.Rate(t + h / 2, X + h / 2 * k1),
                            k3 = p.Rate(t + h / 2, X + h / 2 * k2), k4 = p.Rate(t + h, X + h * k3);
      const Eigen::Vector3d next = X + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      const Eigen::Vector3d w0 = p.ElementInputs(t, X), w1 = p.ElementInputs(t + h, next);
      for (int e = 0; e < 3; ++e) {
        const double b = p.Breakpoints()[e];
        const int before = PieceOf(w0[e], b), after = PieceOf(w1[e], b);
        if (before == after) continue;
        const double edge = (before + after >= 0 ? 1 : -1) * b;  // the breakpoint crossed
        reference_switches[e].push_back(t + h * (edge - w0[e]) / (w1[e] - w0[e]));
        reference_pieces[e].push_back(after);
      }
      X = next;
    }
  }
  // RK4's error at a kink is a few local errors of order h^2 |jump in the second derivative|
  // h ~ 1e-9 each; over the 36 switches and 3 s the reference is good to ~1e-8 of the state's
  // scale (measured: 1e-8), CVODE (rtol 1e-10) to ~1e-9.
  EXPECT_LT(worst, 1e-7 * scale) << "scale " << scale;

  std::vector<std::vector<const ElementSwitch*>> switches(3);
  for (const ElementSwitch& s : stats.switches) switches[s.element].push_back(&s);
  long total = 0;
  for (int e = 0; e < 3; ++e) {
    ASSERT_EQ(switches[e].size(), reference_switches[e].size()) << "element " << e;
    ASSERT_GT(switches[e].size(), 1u)
        << "element " << e << " must switch for the test to mean anything";
    for (std::size_t i = 0; i < switches[e].size(); ++i) {
      EXPECT_EQ(switches[e][i]->piece, reference_pieces[e][i]) << "element " << e << " #" << i;
      // The interpolated crossing of the reference is good to O(h^2) in time, its state error
      // over |dw/dt| adds ~1e-9 s (measured: at most 2.4e-9 s).
      EXPECT_NEAR(switches[e][i]->t_s, reference_switches[e][i], 1e-8)
          << "element " << e << " #" << i;
    }
    total += static_cast<long>(switches[e].size());
  }
  EXPECT_EQ(stats.solver.root_events, total);
  // The sensor output [q; sensor; n...]: y_1 = sat(q + 0.1 v) at every output.
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    const double wz = rec.x[k][0] + p.sensor_rate_gain * rec.x[k][1];
    EXPECT_NEAR(rec.y[k][1], std::clamp(wz, -p.sensor, p.sensor), 1e-14) << "t = " << rec.t[k];
    EXPECT_EQ(rec.y[k][2], rec.x[k][2]);  // n_actuator = a
  }
}

// A digital hold drives a saturation: at the sample t = 0.5 the held value jumps from 0.2 to
// 2 > hi = 1. CVODE cannot see that jump as a root (it happens at a restart), so the regime
// is re-decided after every periodic instant: the switch is at t = 0.5 exactly.
TEST(NonlinearSimulator, HeldInputJumpingPastTheLimitSwitchesAtTheSampleInstant) {
  const double tau = 0.2, hi = 1.0;
  NonlinearSystem s =
      WithElements(Linear(Eigen::MatrixXd::Constant(1, 1, -1.0 / tau), Eigen::MatrixXd::Zero(1, 1),
                          Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Zero(1, 1)),
                   {Saturation("limit", -hi, hi)});
  s.Bn(0, 0) = 1.0 / tau;
  s.Dz(0, 0) = 1.0;
  const SimulationOptions options = Options(1.5, 0.05);
  NonlinearSimulator dut(s, options);
  double held = 0.0;
  dut.AddPeriodicEvent(
      {0.0, 0.25, [&](double t, Eigen::VectorXd&) { held = t >= 0.5 ? 2.0 : 0.2; }});
  Recording rec;
  const NonlinearStatistics stats = dut.Run(
      Eigen::VectorXd::Zero(1), [&](double) { return Eigen::VectorXd::Constant(1, held); }, rec);
  ASSERT_EQ(stats.switches.size(), 1u);
  EXPECT_EQ(stats.switches[0].t_s, 0.5);
  EXPECT_EQ(stats.switches[0].piece, 1);
  EXPECT_EQ(stats.solver.root_events, 0);
  EXPECT_EQ(stats.solver.periodic_instants, 7);  // 0, 0.25, ..., 1.5
  const double y_half = 0.2 * (1 - std::exp(-0.5 / tau));
  const double bound = kGlobalErrorFactor * (options.rtol * hi + options.atol);
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    const double t = rec.t[k];
    const double y =
        t < 0.5 ? 0.2 * (1 - std::exp(-t / tau)) : hi + (y_half - hi) * std::exp(-(t - 0.5) / tau);
    EXPECT_NEAR(rec.y[k][0], y, bound) << "t = " << t;
    EXPECT_EQ(rec.y[k][1], t < 0.5 ? 0.2 : hi) << "t = " << t;  // shown after the update
  }
}

// ---- Placement on named signals
// ------------------------------------------------------------------

StateSpace NamedLoop() {
  StateSpace g;
  g.A = Eigen::Matrix2d{{0.0, 1.0}, {-4.0, -0.4}};
  g.B = Eigen::Matrix2d{{0.0, 0.0}, {3.0, 0.5}};
  g.C = Eigen::Matrix2d{{-2.0, -1.0}, {1.0, 0.0}};
  g.D = Eigen::Matrix2d{{0.0, 0.7}, {0.0, 0.0}};
  g.state_names = {"q", "v"};
  g.input_names = {"act_cmd", "gust"};
  g.output_names = {"law_cmd", "q"};
  return g;
}

TEST(PlaceElements, TakesElementInputsFromOutputsAndDrivesInputs) {
  const StateSpace g = NamedLoop();
  const NonlinearSystem s =
      PlaceElements(g, {{RateLimit("rate", 1.0, 10.0), "law_cmd", "act_cmd"}});
  EXPECT_EQ(s.linear.input_names, std::vector<std::string>{"gust"});
  EXPECT_EQ(s.linear.output_names, g.output_names);
  EXPECT_EQ(s.linear.A, g.A);
  EXPECT_EQ(s.linear.B, g.B.col(1));
  EXPECT_EQ(s.linear.D, g.D.col(1));
  EXPECT_EQ(s.Bn, g.B.col(0));
  EXPECT_EQ(s.Dn, g.D.col(0));
  EXPECT_EQ(s.Cz, g.C.row(0));
  EXPECT_EQ(s.Dz, g.D.block(0, 1, 1, 1));
  ASSERT_EQ(s.num_elements(), 1);
  EXPECT_EQ(s.elements[0].name, "rate");
  EXPECT_NO_THROW(s.CheckConsistent());
}

TEST(PlaceElements, BadPlacementsThrowNamingTheSignal) {
  const StateSpace g = NamedLoop();
  const auto place = [&](std::vector<ElementPlacement> placements) {
    return MessageOf<std::invalid_argument>([&] { PlaceElements(g, placements); });
  };
  EXPECT_EQ(place({{Saturation("sat", -1, 1), "nope", "act_cmd"}}),
            "PlaceElements: element 'sat' input (an output) 'nope' is not one of the system's; "
            "known: law_cmd, q");
  EXPECT_EQ(place({{Saturation("sat", -1, 1), "law_cmd", "nope"}}),
            "PlaceElements: element 'sat' output (an input) 'nope' is not one of the system's; "
            "known: act_cmd, gust");
  EXPECT_EQ(place({{Saturation("a", -1, 1), "law_cmd", "act_cmd"},
                   {Saturation("b", -1, 1), "q", "act_cmd"}}),
            "PlaceElements: input 'act_cmd' is driven by two elements");
  EXPECT_EQ(place({{Saturation("sat", -1, 1), "law_cmd", "gust"}}),
            "PlaceElements: element 'sat' input 'law_cmd' depends directly (D) on an element "
            "output: an algebraic loop; put a state (e.g. an actuator lag) between them");
}

// ---- Errors
// --------------------------------------------------------------------------------------

TEST(NonlinearElement, BadParametersThrowNamingTheElement) {
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { Saturation("s", 1.0, 1.0); }),
            "Saturation 's': lower must be < upper; found lower = 1, upper = 1");
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { Deadband("d", 0.0); }),
            "Deadband 'd': half_width must be > 0 and slope finite; found half_width = 0, "
            "slope = 1");
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { Freeplay("f", -0.1, 2.0); }),
            "Freeplay 'f': gap must be > 0 and stiffness finite; found gap = -0.1, stiffness = 2");
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { RateLimit("r", 0.0, 5.0); }),
            "RateLimit 'r': max_rate and bandwidth_per_s must be > 0; found max_rate = 0, "
            "bandwidth_per_s = 5");
}

TEST(NonlinearSystem, InconsistentSystemsThrowNamingTheMatrixOrElement) {
  const NonlinearSystem good =
      WithElements(Linear(Eigen::Matrix2d::Zero(), Eigen::MatrixXd::Zero(2, 1),
                          Eigen::MatrixXd::Zero(1, 2), Eigen::MatrixXd::Zero(1, 1)),
                   {Saturation("s", -1, 1)});
  const auto check = [](const NonlinearSystem& s) {
    return MessageOf<std::invalid_argument>([&] { s.CheckConsistent(); });
  };
  NonlinearSystem bad = good;
  bad.Bn = Eigen::MatrixXd::Zero(1, 1);
  EXPECT_EQ(check(bad), "NonlinearSystem: Bn is 1x1, expected 2x1 (states x elements)");
  bad = good;
  bad.Dn = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_EQ(check(bad), "NonlinearSystem: Dn is 2x1, expected 1x1 (outputs x elements)");
  bad = good;
  bad.Cz = Eigen::MatrixXd::Zero(1, 3);
  EXPECT_EQ(check(bad), "NonlinearSystem: Cz is 1x3, expected 1x2 (elements x states)");
  bad = good;
  bad.Dz = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_EQ(check(bad), "NonlinearSystem: Dz is 2x1, expected 1x1 (elements x inputs)");
  bad = good;
  bad.elements[0].shape.upper_breakpoint = -2.0;
  EXPECT_EQ(check(bad),
            "NonlinearSystem: element 's' breakpoints must be finite with lower < "
            "upper; found -1, -2");
  bad = good;
  bad.elements[0].shape.slope_above = std::nan("");
  EXPECT_EQ(check(bad),
            "NonlinearSystem: element 's' has a non-finite slope or value, or a "
            "negative rate bandwidth");
  // The constructor checks too.
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] { NonlinearSimulator(bad, {}); }),
                       "element 's' has a non-finite slope"));
}

TEST(NonlinearSimulator, MisuseThrowsInvalidArgument) {
  const StateSpace one_state =
      Linear(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Zero(1, 1),
             Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Zero(1, 1));
  std::vector<NonlinearElement> many(kMaxNonlinearElements + 1, Saturation("s", -1, 1));
  EXPECT_EQ(MessageOf<std::invalid_argument>(
                [&] { NonlinearSimulator(WithElements(one_state, many), {}); }),
            "NonlinearSimulator: 40 elements, at most 39");
  const StateSpace none = Linear(Eigen::MatrixXd::Zero(0, 0), Eigen::MatrixXd::Zero(0, 1),
                                 Eigen::MatrixXd::Zero(1, 0), Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(MessageOf<std::invalid_argument>(
                [&] { NonlinearSimulator(WithElements(none, {Saturation("s", -1, 1)}), {}); }),
            "NonlinearSimulator: no states (neither the linear part nor a rate limit)");

  NonlinearSimulator dut(WithElements(one_state, {RateLimit("r", 1, 1)}), {});
  Recording rec;
  EXPECT_EQ(
      MessageOf<std::invalid_argument>([&] { dut.Run(Eigen::VectorXd::Zero(1), nullptr, rec); }),
      "NonlinearSimulator: x0 has 1 entries, expected 2 (1 states and 1 rate-limit states)");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              dut.Run(
                  Eigen::VectorXd::Zero(2), [](double) { return Eigen::VectorXd::Zero(2); }, rec);
            }),
            "NonlinearSimulator: input function returned 2 values at t = 0 s, expected 1 (the "
            "system's inputs)");
}

}  // namespace
}  // namespace adam
