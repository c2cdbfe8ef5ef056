// Times CVODE (engine/simulator.h) with each linear solver on large, sparse aeroelastic models
// against the exact discretised recursion, all in one process, and prints the time ratios,
// CVODE's statistics and the accuracy reached (max error at the output instants relative to
// max |x|).
//
//   bench_large_models [states=100,600,2400] [t_final_s=2] [repetitions=1] [budget_s=120]
//                      [solvers=klu,dense,modal,auto]
//
// Model: the Goland beam wing (models/beam_wing.h) with stiffness-proportional damping
// C = 2e-4 s K (0.5 % and 0.9 % in the first bending and torsion modes). It overdamps the
// grid's highest modes: undamped, CVODE's steps shrink to about 0.2 .. 0.7 / omega_max (65000
// steps for 0.2 s at 600 states instead of 900). Roger lags 0.1, 0.3, 0.8, so N strips give
// (2 + 3) 2N states: 10, 60, 240 strips for 100, 600, 2400. Flight condition rho = 1.02 kg/m^3
// and 0.8 of the flutter speed found by p-k on the 10-strip wing (undamped, that speed is 0.4 %
// above the converged one). Input: none; the wing is released at t = 0 from its first two
// in-vacuo modes (Release), so the recursion x[k+1] = Phi x[k], Phi = e^(A h) (Transition),
// is exact at the output step h = 1 ms. Each timed run stores every state sample, the
// recursion alike.
//
// A solver whose predicted time exceeds budget_s is skipped with its prediction. CVODE takes
// about the same steps with every solver, so the KLU run's counts serve (klu runs first):
//  - dense: KLU's factorisations times one timed dense LU of I - gamma A at this size, plus
//    its Newton iterations times one dense n x n product (a solve);
//  - modal and auto (auto tries the modal decomposition first, engine/simulator.h): the modal
//    set-up of the same wing with a quarter of the strips, timed, times 4^3 (it is O(n^3)),
//    plus two products per Newton iteration.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/discretize.h"
#include "engine/simulator.h"
#include "models/aeroelastic_state_space.h"
#include "models/beam_wing.h"
#include "models/fitting.h"
#include "models/in_vacuo_modes.h"
#include "models/pk_method.h"
#include "tools/bench/bench_timing.h"

namespace {

using adam::bench::BestOf;
using adam::bench::SplitList;
using adam::bench::ParseSolver;
using adam::bench::StateStore;
using adam::bench::Timing;

constexpr double kDensity = 1.02;          // [kg/m^3], Goland's flutter case
constexpr double kSpeedFraction = 0.8;     // of the flutter speed
constexpr double kOutputStep = 1e-3;       // [s]
constexpr int kFlutterStrips = 10;
constexpr double kStiffnessDamping = 2e-4;   // [s], C = beta K (models/beam_wing.h)
const std::vector<double> kLags = {0.1, 0.3, 0.8};
const std::vector<double> kReducedFrequencies = {0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5,
                                                 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0};
constexpr double kTipPlunge = 0.1;         // h/b at the tip
constexpr double kTipPitch = 0.01;         // [rad]

struct Arguments {
  std::vector<int> states = {100, 600, 2400};
  double t_final_s = 2.0;
  int repetitions = 1;
  double budget_s = 120.0;
  std::vector<std::string> solvers = {"klu", "dense", "modal", "auto"};
};

std::optional<Arguments> ParseArguments(int argc, char** argv) {
  Arguments args;
  if (argc > 1) {
    args.states.clear();
    for (const std::string& item : SplitList(argv[1])) {
      args.states.push_back(std::atoi(item.c_str()));
    }
  }
  if (argc > 2) args.t_final_s = std::atof(argv[2]);
  if (argc > 3) args.repetitions = std::atoi(argv[3]);
  if (argc > 4) args.budget_s = std::atof(argv[4]);
  if (argc > 5) args.solvers = SplitList(argv[5]);
  const int states_per_strip = 2 * (2 + static_cast<int>(kLags.size()));
  for (int states : args.states) {
    if (states < states_per_strip) return std::nullopt;
  }
  for (const std::string& name : args.solvers) {
    if (!ParseSolver(name)) return std::nullopt;
  }
  if (args.states.empty() || !(args.t_final_s > 0) || args.repetitions < 1 ||
      !(args.budget_s > 0)) {
    return std::nullopt;
  }
  return args;
}

adam::BeamWingParameters Wing(int strips) {
  adam::BeamWingParameters wing;
  wing.num_strips = strips;
  wing.stiffness_damping_s = kStiffnessDamping;
  return wing;
}

// p-k flutter speed of the small wing; the large ones differ from it by < 0.4 %.
double FlutterSpeed() {
  const adam::AeroelasticPlant plant =
      adam::MakeBeamWing(Wing(kFlutterStrips), kReducedFrequencies);
  adam::FlutterOptions options;
  options.density = kDensity;
  for (double v = 50.0; v <= 300.0; v += 10.0) options.velocities.push_back(v);
  const adam::PkResult pk = adam::RunPkAnalysis(plant, plant.tables[0], options);
  for (const adam::Crossing& crossing : pk.crossings) {
    if (crossing.kind == adam::Crossing::Kind::kFlutter && crossing.destabilizing) {
      std::printf("flutter (p-k, %d strips, rho %.2f kg/m^3): %.2f m/s, %.2f rad/s\n",
                  kFlutterStrips, kDensity, crossing.speed, crossing.frequency_rad_s);
      return crossing.speed;
    }
  }
  std::fprintf(stderr, "no flutter crossing below 300 m/s\n");
  std::exit(1);
}

struct Model {
  adam::AeroelasticPlant plant;
  adam::StateSpace system;
};

Model BuildModel(int strips, double speed) {
  Model model;
  model.plant = adam::MakeBeamWing(Wing(strips), kReducedFrequencies);
  const adam::AeroelasticPlant& plant = model.plant;
  adam::RogerOptions options;
  options.lags = kLags;
  const adam::RogerFit fit = adam::FitRoger(plant.tables[0], options);
  model.system =
      adam::BuildAeroelasticStateSpace(plant.structure, plant.reference, fit, {kDensity, speed});
  return model;
}

// At rest in the sum of the first two in-vacuo modes (bending, torsion), scaled to h/b = 0.1
// and theta = 0.01 rad at the tip, lag states zero. A smooth shape that is not made of the
// discrete low modes (the continuous beam's tip-load shape) excites the grid's high modes
// enough that CVODE must follow them at rtol 1e-8.
Eigen::VectorXd Release(const adam::AeroelasticPlant& plant, int states) {
  const adam::InVacuoModes modes = adam::ComputeInVacuoModes(plant.structure, plant.units);
  const Eigen::Index n_s = plant.structure.num_structural();
  const Eigen::VectorXd bending = modes.shapes.col(0), torsion = modes.shapes.col(1);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(states);
  x0.head(n_s) = kTipPlunge / bending(n_s - 2) * bending + kTipPitch / torsion(n_s - 1) * torsion;
  return x0;
}

double Density(const Eigen::MatrixXd& a) {
  return static_cast<double>((a.array() != 0.0).count()) / static_cast<double>(a.size());
}

Eigen::Index NumOutputs(double t_final_s) {
  return static_cast<Eigen::Index>(std::floor(t_final_s / kOutputStep + 1e-9)) + 1;
}

void RunRecursion(const Eigen::MatrixXd& phi, const Eigen::VectorXd& x0, Eigen::MatrixXd& out) {
  out.col(0) = x0;
  for (Eigen::Index k = 0; k + 1 < out.cols(); ++k) out.col(k + 1).noalias() = phi * out.col(k);
}

// Seconds of one dense LU of I - gamma A (gamma of a 1e-4 s step), the dense solver's setup.
double DenseFactorisationSeconds(const Eigen::MatrixXd& a) {
  Eigen::MatrixXd m = -1e-4 * a;
  m.diagonal().array() += 1.0;
  return BestOf(1, [&] { Eigen::PartialPivLU<Eigen::MatrixXd> lu(m); }).cpu_s;
}

// Seconds of one product of a dense n x n matrix with a vector: a dense LU solve or half a
// modal solve.
double DenseProductSeconds(const Eigen::MatrixXd& a) {
  const Eigen::VectorXd x = Eigen::VectorXd::Ones(a.cols());
  Eigen::VectorXd y(a.rows());
  return BestOf(3, [&] { y.noalias() = a * x; }).cpu_s;
}

// The modal set-up (eigendecomposition, basis inverse, conditioning) at a quarter of the
// strips, scaled by 4^3.
double ModalSetupSecondsPredicted(int strips, double speed) {
  const int quarter = std::max(1, strips / 4);
  const adam::StateSpace small = BuildModel(quarter, speed).system;
  adam::SimulationOptions options;
  options.linear_solver = adam::LinearSolverKind::kModal;
  const Timing setup = BestOf(1, [&] { adam::Simulator probe(small, options); });
  return setup.cpu_s * std::pow(static_cast<double>(strips) / quarter, 3);
}

struct Reference {
  Eigen::MatrixXd x;
  double scale = 0.0;   // max |x|
  Timing discretise, run;
};

// Phi = e^(A h) by Van Loan's exponential (engine/discretize.h), which balances A first:
// M_bar^-1 K puts 1e13 beside the unit entries of q' = dq/dt at 2400 states, and scaling and
// squaring without balancing (33 squarings of ||A h|| ~ 2e10) left the recursion wrong by 1e-7
// (600 states) to 2e-5 (2400) of max |x| after 2 s. Balanced, ||A h|| falls to 1e4 (600) and
// 2e6 (2400, the overdamped grid modes' -beta omega^2), and the recursion agrees with CVODE at
// rtol 1e-11 to 3e-9 (600) and 2e-7 (2400).
Eigen::MatrixXd Transition(const Eigen::MatrixXd& a) {
  return adam::DiscretizeZeroOrderHold(a, Eigen::MatrixXd::Zero(a.rows(), 0), kOutputStep).Phi;
}

Reference RunReference(const adam::StateSpace& system, const Eigen::VectorXd& x0,
                       const Arguments& args) {
  Reference ref;
  Eigen::MatrixXd phi;
  ref.discretise = BestOf(1, [&] { phi = Transition(system.A); });
  ref.x.resize(system.num_states(), NumOutputs(args.t_final_s));
  ref.run = BestOf(args.repetitions, [&] { RunRecursion(phi, x0, ref.x); });
  ref.scale = ref.x.cwiseAbs().maxCoeff();
  return ref;
}

struct SolverRun {
  std::string name;
  Timing setup, run;
  adam::SolverStatistics stats;
  double max_error = 0.0;
  std::optional<double> predicted_s;
};

SolverRun RunSolver(const std::string& name, const adam::StateSpace& system,
                    const Eigen::VectorXd& x0, const Reference& ref, const Arguments& args) {
  adam::SimulationOptions options;
  options.t_final = args.t_final_s;
  options.output_step = kOutputStep;
  options.rtol = 1e-8;
  // Far below rtol times the response, so that rtol governs.
  options.atol = 1e-12 * ref.scale;
  options.linear_solver = *ParseSolver(name);
  SolverRun result;
  result.name = name;
  std::optional<adam::Simulator> dut;
  result.setup = BestOf(1, [&] { dut.emplace(system, options); });
  StateStore store;
  store.x.resize(ref.x.rows(), ref.x.cols());
  result.run = BestOf(args.repetitions, [&] {
    store.count = 0;
    result.stats = dut->Run(x0, nullptr, store);
  });
  result.max_error = (store.x - ref.x).cwiseAbs().maxCoeff() / ref.scale;
  return result;
}

void PrintHeader() {
  std::printf("  %-6s %8s %9s %9s %7s %8s %8s %8s %7s %7s %4s %6s %7s %9s  %s\n", "solver",
              "setup_s", "run_cpu_s", "run_wall", "pred_s", "x_rec", "x_rectot", "x_dense",
              "steps", "nfe", "nje", "nsetup", "nni", "max_err", "used");
}

// pred_s: the skip rule's prediction of set-up plus run; x_rec: run cpu over the recursion's;
// x_rectot: set-up plus run over discretisation plus recursion; x_dense: run cpu over the dense
// solver's (when it ran).
void PrintRow(const SolverRun& r, const Reference& ref, const std::optional<SolverRun>& dense) {
  const double total = r.setup.cpu_s + r.run.cpu_s;
  const double reference_total = ref.discretise.cpu_s + ref.run.cpu_s;
  char versus_dense[16] = "-", predicted[16] = "-";
  if (dense) {
    std::snprintf(versus_dense, sizeof versus_dense, "%.2f", r.run.cpu_s / dense->run.cpu_s);
  }
  if (r.predicted_s) std::snprintf(predicted, sizeof predicted, "%.1f", *r.predicted_s);
  std::printf("  %-6s %8.3f %9.3f %9.3f %7s %8.2f %8.2f %8s %7ld %7ld %4ld %6ld %7ld %9.2e  %s\n",
              r.name.c_str(), r.setup.cpu_s, r.run.cpu_s, r.run.wall_s, predicted,
              r.run.cpu_s / ref.run.cpu_s, total / reference_total, versus_dense, r.stats.steps,
              r.stats.rhs_evals, r.stats.jac_evals, r.stats.linear_setups,
              r.stats.nonlinear_iterations, r.max_error, r.stats.linear_solver.c_str());
}

// The predicted seconds of a solver that may be too slow, or nothing when it is not predicted.
// CVODE takes about the same steps and Newton iterations with every solver (the same
// tolerances on the same system), so KLU's counts stand for the others'.
std::optional<double> Prediction(const std::string& name, const adam::StateSpace& system,
                                 int strips, double speed, const std::optional<SolverRun>& klu) {
  if (!klu || (name != "dense" && name != "modal" && name != "auto")) return std::nullopt;
  const double solves = static_cast<double>(klu->stats.nonlinear_iterations);
  const double product = DenseProductSeconds(system.A);
  if (name == "dense") {
    return static_cast<double>(klu->stats.linear_setups) * DenseFactorisationSeconds(system.A) +
           solves * product;
  }
  return ModalSetupSecondsPredicted(strips, speed) + 2.0 * solves * product;
}

// One line of the table: a run, or why a solver was skipped.
struct Row {
  std::optional<SolverRun> run;
  std::string skipped;
};

void BenchmarkSize(int requested_states, double speed, const Arguments& args) {
  const int states_per_strip = 2 * (2 + static_cast<int>(kLags.size()));
  const int strips = (requested_states + states_per_strip / 2) / states_per_strip;
  Model model;
  const Timing build = BestOf(1, [&] { model = BuildModel(strips, speed); });
  const adam::StateSpace& system = model.system;
  const int n = system.num_states();
  const Eigen::VectorXd x0 = Release(model.plant, n);
  std::printf("\n%d strips, %d states: A has %ld nonzeros, nnz/n^2 = %.5f (%.1f per row); "
              "model build cpu %.2f s\n",
              strips, n, static_cast<long>((system.A.array() != 0.0).count()), Density(system.A),
              Density(system.A) * n, build.cpu_s);
  const Reference ref = RunReference(system, x0, args);
  std::printf("  recursion: discretisation (balanced Van Loan) cpu %.3f s once, run cpu %.3f s, "
              "wall %.3f s (%ld outputs, best of %d); max |x| = %.3g\n",
              ref.discretise.cpu_s, ref.run.cpu_s, ref.run.wall_s,
              static_cast<long>(ref.x.cols()), args.repetitions, ref.scale);
  std::vector<Row> rows;
  std::optional<SolverRun> klu, dense;
  for (const std::string& name : args.solvers) {
    const std::optional<double> predicted = Prediction(name, system, strips, speed, klu);
    if (predicted && *predicted > args.budget_s) {
      std::ostringstream why;
      why << name << " skipped: predicted " << std::lround(*predicted) << " s > budget "
          << args.budget_s << " s ("
          << (name == "dense" ? "KLU's factorisations x one dense LU, its solves x one product"
                              : "modal set-up at a quarter of the strips x 64, solves x two "
                                "products")
          << ")";
      rows.push_back({std::nullopt, why.str()});
      continue;
    }
    SolverRun run = RunSolver(name, system, x0, ref, args);
    run.predicted_s = predicted;
    if (name == "klu") klu = run;
    if (name == "dense") dense = run;
    rows.push_back({run, ""});
  }
  PrintHeader();
  for (const Row& row : rows) {
    if (row.run) {
      PrintRow(*row.run, ref, dense);
    } else {
      std::printf("  %s\n", row.skipped.c_str());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Line-buffered, so that a long run shows each size's table as it is finished.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const std::optional<Arguments> args = ParseArguments(argc, argv);
  if (!args) {
    std::fprintf(stderr,
                 "usage: %s [states=100,600,2400 (each >= 10)] [t_final_s=2] [repetitions=1] "
                 "[budget_s=120] [solvers=klu,dense,modal,auto]\n",
                 argv[0]);
    return 2;
  }
  const double flutter_speed = FlutterSpeed();
  const double speed = kSpeedFraction * flutter_speed;
  std::printf("simulating at %.2f m/s (%.2f V_f), %.3g s, outputs every %.3g s, rtol 1e-8, "
              "released from in-vacuo modes 1 and 2\n",
              speed, kSpeedFraction, args->t_final_s, kOutputStep);
  for (int states : args->states) BenchmarkSize(states, speed, *args);
  return 0;
}
