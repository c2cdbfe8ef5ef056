#pragma once
// Small hand-built results for the output-layer tests: result_file_test.cc reads them back with
// the HDF5 C API, write_sample_result.cc writes the same file for read_h5.py (h5py), which
// recomputes the formulas below independently with numpy. Keep the two in step.
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "models/aeroelastic_plant.h"
#include "models/flutter_analysis.h"
#include "models/rational_fit.h"
#include "outputs/result_file.h"

namespace adam::sample {

inline const std::vector<double> kTableK = {0.0, 0.1, 0.3, 0.6, 1.0, 2.0};
constexpr double kLag = 0.2;
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr int kRows = 2, kCols = 3;  // two structural coordinates, one control surface

// Roger coefficients A0..A3 with one lag, distinct in every element so that a transposed or
// permuted write shows: A_m(i, j) = (m + 1) * (1 + i) + 0.1 * j * (m + 2).
inline RogerFit MakeRoger() {
  RogerFit fit;
  fit.lags = {kLag};
  for (int m = 0; m < 4; ++m) {
    Eigen::MatrixXd a(kRows, kCols);
    for (int i = 0; i < kRows; ++i) {
      for (int j = 0; j < kCols; ++j) a(i, j) = (m + 1) * (1.0 + i) + 0.1 * j * (m + 2);
    }
    fit.coefficients.push_back(a);
  }
  fit.k_min = kTableK.front();
  fit.k_max = kTableK.back();
  Eigen::MatrixXd e(kRows, kCols);
  e << 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3;
  fit.errors = {e, 0.5 * e, 0.25 * e, 0.125 * e};
  return fit;
}

// The table is the Roger model plus a k^3 term the fit cannot represent:
// Q_ij(ik) = Roger_ij(ik) + 0.01 (i + 1) (j + 1) k^3.
inline AeroTable MakeTable() {
  const RogerFit roger = MakeRoger();
  AeroTable table;
  table.mach = 0.3;
  table.reduced_frequencies = kTableK;
  for (double k : kTableK) {
    const std::complex<double> p(0.0, k);
    Eigen::MatrixXcd q(kRows, kCols);
    for (int i = 0; i < kRows; ++i) {
      for (int j = 0; j < kCols; ++j) {
        q(i, j) = roger.coefficients[0](i, j) + roger.coefficients[1](i, j) * p +
                  roger.coefficients[2](i, j) * p * p +
                  roger.coefficients[3](i, j) * p / (p + kLag) +
                  0.01 * (i + 1) * (j + 1) * k * k * k;
      }
    }
    table.matrices.push_back(q);
  }
  return table;
}

// N_m(i, j) = 1 + m + i - 0.5 j, D = 1 + d1 p + d2 p^2 on the k range [k_min, k_max].
inline PadeFit MakePade(double k_min, double k_max, double d1, double d2) {
  PadeFit fit;
  fit.numerator_order = 2;
  fit.denominator_order = 2;
  fit.denominator = Eigen::Vector3d(1.0, d1, d2);
  for (int m = 0; m <= 2; ++m) {
    Eigen::MatrixXd n(kRows, kCols);
    for (int i = 0; i < kRows; ++i) {
      for (int j = 0; j < kCols; ++j) n(i, j) = 1.0 + m + i - 0.5 * j;
    }
    fit.numerator.push_back(n);
  }
  fit.k_min = k_min;
  fit.k_max = k_max;
  Eigen::MatrixXd e(kRows, kCols);
  e << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  fit.errors = {e, e / 2, e / 3, e / 4};
  return fit;
}

inline AeroelasticPlant MakePlant() {
  AeroelasticPlant plant;
  plant.name = "sample section";
  plant.structure.coordinates = {"h/b", "alpha"};
  plant.structure.control_surfaces = {"beta"};
  plant.structure.mass.resize(2, 2);
  plant.structure.mass << 1.0, 0.2, 0.2, 0.25;
  plant.structure.stiffness.resize(2, 2);
  plant.structure.stiffness << 4.0, 0.0, 0.0, 25.0;
  plant.structure.mass_sc.resize(2, 1);
  plant.structure.mass_sc << 0.01, 0.02;
  plant.reference.semichord = 0.5;
  plant.reference.reference_area = 0.25;
  plant.tables = {MakeTable()};
  return plant;
}

// Eigenvalue of branch b at velocity v: s = -(1 - 0.1 v) (b + 1) + i 2 pi (b + 1) (5 - 0.05 v).
inline VelocityRootLocus MakeLocus() {
  VelocityRootLocus locus;
  locus.fit = "roger";
  locus.density = 1.225;
  locus.velocities = {5.0, 10.0, 15.0, 20.0};
  locus.branch_names = {"h/b", "alpha"};
  locus.eigenvalues.resize(2, 4);
  for (int b = 0; b < 2; ++b) {
    for (int v = 0; v < 4; ++v) {
      const double speed = locus.velocities[v];
      locus.eigenvalues(b, v) = {-(1.0 - 0.1 * speed) * (b + 1),
                                 kTwoPi * (b + 1) * (5.0 - 0.05 * speed)};
    }
  }
  return locus;
}

inline PkCurves MakePk() {
  PkCurves pk;
  pk.density = 1.225;
  pk.velocities = {5.0, 10.0, 15.0};
  pk.mode_names = {"h/b", "alpha"};
  pk.damping_ratio.resize(2, 3);
  pk.damping_ratio << 0.05, 0.01, -0.02, 0.08, 0.07, 0.06;
  pk.frequency_hz.resize(2, 3);
  pk.frequency_hz << 4.0, 4.5, 5.0, 10.0, 9.5, 9.0;
  return pk;
}

// Two p-k tracks at three speeds; the second turns into a real root (g undefined) at the last.
inline PkResult MakePkResult() {
  PkResult pk;
  pk.density = 1.225;
  pk.velocities = {5.0, 10.0, 15.0};
  const std::vector<std::vector<std::complex<double>>> s = {
      {{-0.5, 25.0}, {-0.2, 27.0}, {0.1, 29.0}}, {{-1.0, 60.0}, {-2.0, 30.0}, {-3.0, 0.0}}};
  const char* names[] = {"h/b", "alpha"};
  for (int m = 0; m < 2; ++m) {
    PkModeTrack track;
    track.mode = names[m];
    track.eigenvalues = s[m];
    for (int v = 0; v < 3; ++v) {
      const std::complex<double> z = s[m][v];
      track.damping.push_back(z.imag() != 0.0 ? 2.0 * z.real() / std::abs(z.imag())
                                              : std::nan(""));
      track.frequency_rad_s.push_back(std::abs(z.imag()));
      track.reduced_frequency.push_back(0.5 * std::abs(z.imag()) / pk.velocities[v]);
    }
    pk.modes.push_back(track);
  }
  return pk;
}

inline Crossing MakeCrossing(Crossing::Kind kind, const std::string& method,
                             const std::string& fit, double speed, double omega,
                             const std::string& mode, bool destabilizing) {
  Crossing c;
  c.kind = kind;
  c.method = method;
  c.fit = fit;
  c.fit_kind = fit.empty() ? "" : "roger";
  c.speed = speed;
  c.frequency_rad_s = omega;
  c.reduced_frequency = omega * 0.5 / speed;
  c.mode = mode;
  c.destabilizing = destabilizing;
  c.eigenvalue = {0.0, omega};
  return c;
}

inline std::vector<Crossing> MakeCrossings() {
  using Kind = Crossing::Kind;
  return {MakeCrossing(Kind::kFlutter, "root-locus", "roger", 218.76, 64.943, "alpha", true),
          MakeCrossing(Kind::kDivergence, "root-locus", "roger", 282.9, 0.0, "alpha", true),
          MakeCrossing(Kind::kFlutter, "p-k", "", 218.3915, 64.8984, "alpha", true),
          MakeCrossing(Kind::kFlutter, "p-k", "", 250.125, 60.5, "h/b", false),
          MakeCrossing(Kind::kDivergence, "p-k", "", 282.8427, 0.0, "alpha", true)};
}

// Simulation sample at row r: t = r * dt, x = {sin t, cos t, r}, y = {t^2}.
constexpr double kDt = 1e-3;
inline double SampleTime(long r) { return static_cast<double>(r) * kDt; }
inline Eigen::VectorXd SampleState(long r) {
  const double t = SampleTime(r);
  return Eigen::Vector3d(std::sin(t), std::cos(t), static_cast<double>(r));
}
inline Eigen::VectorXd SampleOutput(long r) {
  const double t = SampleTime(r);
  return Eigen::VectorXd::Constant(1, t * t);
}

inline TimeHistorySpec MakeHistorySpec(const std::string& name) {
  TimeHistorySpec spec;
  spec.name = name;
  spec.fit = "roger";
  spec.velocity = 150.0;
  spec.density = 1.225;
  spec.state_names = {"h/b", "alpha", "counter"};
  spec.state_units = {"1", "rad", "1"};
  spec.output_names = {"lift"};
  spec.output_units = {"N"};
  return spec;
}

inline SolverStatistics MakeStatistics() {
  SolverStatistics s;
  s.steps = 1234;
  s.rhs_evals = 2345;
  s.jac_evals = 12;
  s.linear_setups = 34;
  s.error_test_failures = 5;
  s.nonlinear_iterations = 2000;
  s.nonlinear_convergence_failures = 1;
  s.linear_solver = "dense";
  return s;
}

inline Provenance MakeProvenance() {
  return {"decks/sample.yaml", "name: sample\n# comment with UTF-8: \xce\xb1 = 0.1\nfits: []\n",
          "adam run decks/sample.yaml -o sample.h5"};
}

// Writes every group of a result file (history of `history_rows` rows) and commits it.
inline void WriteSampleFile(const std::string& path, long history_rows) {
  const AeroelasticPlant plant = MakePlant();
  ResultFile file(path, plant.units);
  file.WriteProvenance(MakeProvenance());
  file.WriteModel(plant);
  file.WriteFit("roger", MakeRoger(), plant.tables[0]);
  file.WriteFit("pade", MakePade(0.0, 1.0, 0.5, 0.1), plant.tables[0]);
  file.WritePadeRanges("pade_ranges",
                       {MakePade(0.0, 0.5, 0.5, 0.1), MakePade(0.5, 2.0, 0.8, 0.2)},
                       plant.tables[0]);
  file.WriteRootLocus(MakeLocus());
  file.WritePk(MakePk());
  file.WriteCrossings(MakeCrossings());
  TimeHistoryWriter history = file.StartTimeHistory(MakeHistorySpec("gust"));
  for (long r = 0; r < history_rows; ++r) {
    history.Append(SampleTime(r), SampleState(r), SampleOutput(r));
  }
  history.Finish(MakeStatistics());
  file.Commit();
}

}  // namespace adam::sample
