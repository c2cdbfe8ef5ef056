#include "tools/cli/job.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "engine/errors.h"
#include "engine/excitation.h"
#include "engine/hybrid_simulation.h"
#include "engine/response_identification.h"
#include "engine/simulator.h"
#include "models/aeroelastic_state_space.h"
#include "models/fitting.h"
#include "models/pk_method.h"
#include "models/closed_loop_analysis.h"
#include "models/velocity_root_locus.h"
#include "outputs/result_file.h"
#include "outputs/summary.h"
#include "tools/cli/closed_loop_job.h"
#include "tools/cli/job_steps.h"

namespace adam::cli {
namespace {

// States are "q:x" in the plant alone and "plant.q:x" in a closed loop.
Eigen::VectorXd InitialState(const StateSpace& system, const SimulationSpec& spec,
                             const std::string& prefix) {
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(system.num_states());
  auto set = [&](const std::string& state, double value) {
    const auto it = std::find(system.state_names.begin(), system.state_names.end(), prefix + state);
    if (it == system.state_names.end()) {
      throw std::invalid_argument("state '" + prefix + state + "' is not in the state space");
    }
    x0(it - system.state_names.begin()) = value;
  };
  for (const InitialCondition& ic : spec.initial_conditions) {
    set(DerivativeName("q", 0) + ":" + ic.coordinate, ic.displacement);
    set(DerivativeName("q", 1) + ":" + ic.coordinate, ic.velocity);
  }
  return x0;
}

LinearSolverKind ToSolverKind(const std::string& name) {
  if (name == "dense") return LinearSolverKind::kDense;
  if (name == "klu") return LinearSolverKind::kKlu;
  if (name == "modal") return LinearSolverKind::kModal;
  return LinearSolverKind::kAuto;
}

// Derivative order of a state or output name "q:x", "qdot:x", "qddot:x", "q(3):x", "lag1:x".
std::string UnitOfSignal(const std::string& qualified, const ModalStructure& structure,
                         const UnitSystem& units) {
  const std::string plant = "plant.";
  const std::string name =
      qualified.rfind(plant, 0) == 0 ? qualified.substr(plant.size()) : qualified;
  const auto colon = name.find(':');
  if (colon == std::string::npos) return "1";  // a control-system signal: the deck's own unit
  const std::string base = name.substr(0, colon), coordinate = name.substr(colon + 1);
  const auto it = std::find(structure.coordinates.begin(), structure.coordinates.end(), coordinate);
  const std::string unit =
      it == structure.coordinates.end()
          ? "1"
          : structure.coordinate_unit(static_cast<int>(it - structure.coordinates.begin()));
  for (int order = 0; order < 8; ++order) {
    if (base != DerivativeName("q", order)) continue;
    if (order == 0) return unit;
    return unit + "/" + units.time + (order > 1 ? "^" + std::to_string(order) : "");
  }
  return unit;  // aerodynamic lag states carry the coordinate's unit
}

std::vector<std::string> UnitsOf(const std::vector<std::string>& names, const AeroelasticPlant& plant) {
  std::vector<std::string> units;
  for (const std::string& n : names) units.push_back(UnitOfSignal(n, plant.structure, plant.units));
  return units;
}

// Passes samples to the HDF5 writer and keeps the last displacement outputs of the free
// response (after `free_after_s`, when the command inputs have ended) for identifying its
// modes; the window is bounded, so memory stays flat however long the run.
// Fewer free-response samples than this are not worth identifying.
constexpr int kMinimumFreeSamples = 50;

class IdentificationTee : public OutputSink {
 public:
  IdentificationTee(OutputSink& file, int num_coordinates, double free_after_s)
      : file_(file), num_coordinates_(num_coordinates), free_after_s_(free_after_s) {}

  void Append(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& y) override {
    file_.Append(t, x, y);
    if (t < free_after_s_) return;
    window_.push_back(y.head(num_coordinates_));
    if (static_cast<int>(window_.size()) > kWindow) window_.pop_front();
  }

  Eigen::MatrixXd Samples() const {
    Eigen::MatrixXd samples(window_.size(), num_coordinates_);
    for (size_t i = 0; i < window_.size(); ++i) samples.row(i) = window_[i].transpose();
    return samples;
  }

 private:
  static constexpr int kWindow = 4000;
  OutputSink& file_;
  int num_coordinates_;
  double free_after_s_;
  std::deque<Eigen::VectorXd> window_;
};

// The eigenvalue a time history must show: the flutter branch's (nearest to the crossing
// eigenvalue) when the speed was set from a flutter crossing, else the least-damped oscillatory
// one.
std::complex<double> PredictedEigenvalue(const StateSpace& system, const Crossing* flutter) {
  Eigen::EigenSolver<Eigen::MatrixXd> eig(system.A, false);
  std::complex<double> best(std::numeric_limits<double>::quiet_NaN(), 0.0);
  double best_score = std::numeric_limits<double>::infinity();
  for (const auto& s : eig.eigenvalues()) {
    if (s.imag() <= 0) continue;
    const double score = flutter ? std::abs(s - flutter->eigenvalue) : -s.real();
    if (score < best_score) best_score = score, best = s;
  }
  return best;
}

// The same for a sampled-data loop, from the z-roots of its frame T: s = ln(z) / T with the
// alias i 2 pi n / T nearest the flutter crossing's s (when there is one).
std::complex<double> PredictedEigenvalue(const SampledDataSystem& loop, const Crossing* flutter) {
  Eigen::EigenSolver<Eigen::MatrixXd> eig(loop.system.A, false);
  const double T = loop.frame_s;
  std::complex<double> best(std::numeric_limits<double>::quiet_NaN(), 0.0);
  double best_score = std::numeric_limits<double>::infinity();
  for (const auto& z : eig.eigenvalues()) {
    if (z.imag() < 0 || std::abs(z) == 0.0) continue;
    std::complex<double> s = std::log(z) / T;
    if (flutter) {
      const double n = std::round((flutter->eigenvalue.imag() - s.imag()) * T / (2.0 * M_PI));
      s += std::complex<double>(0.0, 2.0 * M_PI * n / T);
    }
    const double score = flutter ? std::abs(s - flutter->eigenvalue) : -s.real();
    if (s.imag() > 0 && score < best_score) best_score = score, best = s;
  }
  return best;
}

std::string DescribeSolver(const SolverStatistics& stats) {
  return std::to_string(stats.steps) + " CVODE steps, " + std::to_string(stats.linear_setups) +
         " linear setups (" + stats.linear_solver + ")";
}

std::string DescribeSolver(const HybridStatistics& stats) {
  const std::string instants =
      std::to_string(stats.sample_instants) + " digital instants (samples and delayed outputs)";
  if (stats.method == "exact") {
    return instants + ", exact propagation between them (" +
           std::to_string(stats.exponentials) + " matrix exponentials)";
  }
  return instants + ", " + DescribeSolver(stats.cvode);
}

void ReportResponse(const SimulationSpec& spec, double velocity, std::complex<double> predicted,
                    const Crossing* flutter, const IdentificationTee& tee,
                    const std::string& solver, const UnitSystem& units, std::ostream& out) {
  out << "simulation " << spec.name << ": V = " << velocity << " " << units.velocity() << ", "
      << solver << "\n";
  if (!std::isfinite(predicted.real())) return;
  if (tee.Samples().rows() < kMinimumFreeSamples) {
    out << "  (fewer than " << kMinimumFreeSamples
        << " samples after the inputs end: no free response to identify)\n";
    return;
  }
  ModeIdentification found = IdentifyModes(tee.Samples(), spec.output_step);
  const IdentifiedMode* nearest = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const IdentifiedMode& m : found.modes) {
    const double d = std::abs(std::complex<double>(m.sigma_per_s, m.omega_rad_s) - predicted);
    if (d < best) best = d, nearest = &m;
  }
  if (!nearest) return;
  const double difference = 100.0 * (nearest->sigma_per_s - predicted.real()) / std::abs(predicted.real());
  out << std::setprecision(6) << (flutter ? "  flutter-branch eigenvalue" : "  least-damped eigenvalue  ")
      << " sigma = " << predicted.real()
      << " 1/" << units.time << ", omega = " << predicted.imag() << " " << units.rate() << "\n"
      << "  from the time history     sigma = " << nearest->sigma_per_s << " 1/" << units.time
      << ", omega = " << nearest->omega_rad_s << " " << units.rate() << "  (growth rate "
      << std::showpos << difference << std::noshowpos << " %, "
      << (nearest->sigma_per_s > 0 ? "grows" : "decays") << ")\n";
}

// Crossings of the plant alone and of the closed loop, and the FCS when the deck has one.
struct AnalysedLoops {
  std::vector<Crossing> open, closed;
  const ClosedLoopBuilder* builder = nullptr;
};

HybridMethod ToHybridMethod(const std::string& name) {
  if (name == "exact") return HybridMethod::kExact;
  if (name == "cvode") return HybridMethod::kCvode;
  return HybridMethod::kAuto;
}

// The simulation's command inputs as u(t) over the named inputs (each input's excitations
// summed), with the times where u jumps or kinks; a null function when there are none.
struct CommandInputs {
  InputFunction function;
  std::vector<double> breakpoints_s;
  double end_s = -std::numeric_limits<double>::infinity();   // the inputs are constant after
};
CommandInputs MakeCommandInputs(const SimulationSpec& spec,
                                const std::vector<std::string>& input_names) {
  CommandInputs inputs;
  if (spec.inputs.empty()) return inputs;
  std::vector<std::pair<Eigen::Index, Excitation>> terms;
  for (const SimulationInput& input : spec.inputs) {
    const auto it = std::find(input_names.begin(), input_names.end(), input.signal);
    if (it == input_names.end()) {
      throw std::invalid_argument("simulation '" + spec.name + "': input '" + input.signal +
                                  "' is not an input of the simulated loop");
    }
    terms.emplace_back(it - input_names.begin(), input.excitation);
    const std::vector<double> jumps = Discontinuities(input.excitation);
    inputs.breakpoints_s.insert(inputs.breakpoints_s.end(), jumps.begin(), jumps.end());
    const Excitation& e = input.excitation;
    const bool endless = e.kind == ExcitationKind::kSine && std::isinf(e.duration_s);
    inputs.end_s = std::max(inputs.end_s, endless ? std::numeric_limits<double>::infinity()
                                                  : jumps.empty() ? e.start_s : jumps.back());
  }
  const auto size = static_cast<Eigen::Index>(input_names.size());
  inputs.function = [terms, size](double t) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(size);
    for (const auto& [index, excitation] : terms) u(index) += Evaluate(excitation, t);
    return u;
  };
  return inputs;
}

SimulationOptions ToSimulationOptions(const SimulationSpec& spec) {
  SimulationOptions options;
  options.t_final = spec.duration;
  options.output_step = spec.output_step;
  options.rtol = spec.rtol;
  options.atol = spec.atol;
  options.linear_solver = ToSolverKind(spec.linear_solver);
  return options;
}

TimeHistorySpec HistoryOf(const SimulationSpec& spec, const std::string& fit, double velocity,
                          double density, const StateSpace& system,
                          const std::vector<std::string>& output_names,
                          const AeroelasticPlant& plant) {
  TimeHistorySpec history;
  history.name = spec.name;
  history.fit = fit;
  history.velocity = velocity;
  history.density = density;
  history.state_names = system.state_names;
  history.state_units = UnitsOf(system.state_names, plant);
  history.output_names = output_names;
  history.output_units = UnitsOf(output_names, plant);
  return history;
}

// A closed loop with digital segments, simulated as the sampled-data system it is: the
// outputs are the continuous part's, then the held digital outputs.
void RunSampledSimulation(const Deck& deck, const SimulationSpec& spec, const JobFit& fit,
                          const FlightCondition& condition, const Crossing* flutter,
                          const ClosedLoopBuilder& builder, ResultFile& file, std::ostream& out) {
  const HybridSystem hybrid = builder.BuildHybrid(
      BuildAeroelasticStateSpace(deck.plant.structure, deck.plant.reference, fit.named.fit,
                                 condition),
      condition);
  std::vector<std::string> outputs = hybrid.continuous.output_names;
  outputs.insert(outputs.end(), hybrid.continuous.input_names.begin(),
                 hybrid.continuous.input_names.begin() + hybrid.num_held);
  TimeHistoryWriter writer = file.StartTimeHistory(HistoryOf(
      spec, fit.named.name, condition.velocity, condition.density, hybrid.continuous, outputs,
      deck.plant));
  const CommandInputs inputs = MakeCommandInputs(
      spec, {hybrid.continuous.input_names.begin() + hybrid.num_held,
             hybrid.continuous.input_names.end()});
  IdentificationTee tee(writer, deck.plant.structure.num_structural(), inputs.end_s);
  SimulationOptions options = ToSimulationOptions(spec);
  options.input_breakpoints_s = inputs.breakpoints_s;
  HybridStatistics stats =
      SimulateHybrid(hybrid, InitialState(hybrid.continuous, spec, "plant."), inputs.function,
                     options, tee, ToHybridMethod(spec.hybrid_method));
  stats.cvode.linear_solver = stats.method;
  writer.Finish(stats.cvode);
  ReportResponse(spec, condition.velocity, PredictedEigenvalue(DiscretizeSampledData(hybrid), flutter),
                 flutter, tee, DescribeSolver(stats), deck.plant.units, out);
}

void RunSimulations(const Deck& deck, const std::vector<JobFit>& fits, const AnalysedLoops& loops,
                    ResultFile& file, std::ostream& out) {
  for (const SimulationSpec& spec : deck.simulations) {
    const JobFit* fit = &FindFit(fits, spec.fit);
    double velocity = spec.velocity.value_or(0.0);
    const Crossing* flutter = nullptr;
    const char* loop = spec.closed_loop ? "closed-loop" : "open-loop";
    if (spec.flutter_fraction) {
      flutter = LowestFlutter(spec.closed_loop ? loops.closed : loops.open, spec.fit);
      if (!flutter) {
        throw NumericalError("simulation '" + spec.name + "' asks for " +
                             std::to_string(*spec.flutter_fraction) + " x the " + loop +
                             " flutter speed of fit '" + spec.fit +
                             "', but its root locus found no flutter crossing");
      }
      velocity = *spec.flutter_fraction * flutter->speed;
      fit = &FindFit(fits, flutter->fit);
    }
    const double density = spec.density > 0 ? spec.density : deck.flutter->density;
    const FlightCondition condition{density, velocity};
    if (spec.closed_loop && loops.builder->fcs().sampled_data()) {
      RunSampledSimulation(deck, spec, *fit, condition, flutter, *loops.builder, file, out);
      continue;
    }
    const StateSpace system =
        spec.closed_loop
            ? BuildClosedLoop(deck.plant, fit->named.fit, *loops.builder, condition)
            : BuildAeroelasticStateSpace(deck.plant.structure, deck.plant.reference,
                                         fit->named.fit, condition);
    TimeHistoryWriter writer = file.StartTimeHistory(HistoryOf(
        spec, fit->named.name, velocity, density, system, system.output_names, deck.plant));
    const CommandInputs inputs = MakeCommandInputs(spec, system.input_names);
    IdentificationTee tee(writer, deck.plant.structure.num_structural(), inputs.end_s);
    SimulationOptions options = ToSimulationOptions(spec);
    options.input_breakpoints_s = inputs.breakpoints_s;
    const SolverStatistics stats =
        SimulateLti(system, InitialState(system, spec, spec.closed_loop ? "plant." : ""),
                    inputs.function, options, tee);
    writer.Finish(stats);
    ReportResponse(spec, velocity, PredictedEigenvalue(system, flutter), flutter, tee,
                   DescribeSolver(stats), deck.plant.units, out);
  }
}

std::string ResultPath(const Deck& deck, const JobRequest& request) {
  if (!request.hdf5_path.empty()) return request.hdf5_path;
  if (!deck.outputs.hdf5.empty()) return deck.outputs.hdf5;
  return std::filesystem::path(deck.path).stem().string() + ".h5";
}

// "table.json" -> "table.closed_loop.json"
std::string ClosedLoopJsonPath(const std::string& json) {
  std::filesystem::path path(json);
  return (path.parent_path() / (path.stem().string() + ".closed_loop" + path.extension().string()))
      .string();
}

void WriteText(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary);
    file << text;
    if (!file) throw std::runtime_error("cannot write " + temporary);
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace

int RunJob(const Deck& deck, const JobRequest& request, std::ostream& out) {
  const std::string path = ResultPath(deck, request);
  ResultFile file(path, deck.plant.units);
  file.WriteProvenance({deck.path, deck.text, request.command_line});
  file.WriteModel(deck.plant);
  out << deck.plant.name << "\n\n";

  const std::vector<JobFit> fits = MakeFits(deck, file);
  std::vector<NamedFit> named;
  for (const JobFit& f : fits) named.push_back(f.named);
  out << FormatFitSummary(named) << "\n";

  AnalysedLoops loops;
  if ((request.flutter || request.simulations) && deck.flutter) {
    const FlutterRun run = RunFlutter(deck, fits, nullptr, out);
    for (const VelocityRootLocus& locus : run.loci) file.WriteRootLocus(locus);
    if (run.pk) file.WritePk(*run.pk);
    file.WriteCrossings(run.crossings);
    loops.open = run.crossings;
    if (request.flutter) out << FormatCrossingTable(loops.open, deck.plant.units) << "\n";
  }
  std::optional<ClosedLoopBuilder> builder;
  ClosedLoopOutcome closed;
  if (deck.fcs) {
    builder.emplace(deck.plant.structure, *deck.fcs);
    loops.builder = &*builder;
    if (request.flutter || request.simulations) {
      closed = RunClosedLoop(deck, fits, *builder, request.flutter, file, out);
      loops.closed = closed.crossings;
    }
  }
  if (request.simulations) RunSimulations(deck, fits, loops, file, out);

  const std::string json = request.json_path.empty() ? deck.outputs.json : request.json_path;
  file.Commit();
  if (!json.empty()) {
    WriteText(json, FormatCrossingsJson(loops.open, deck.plant.units));
    out << "wrote " << json << "\n";
    if (deck.fcs) {
      const std::string closed_json = ClosedLoopJsonPath(json);
      const MarginSurvey* margins = closed.margins ? &*closed.margins : nullptr;
      WriteText(closed_json, FormatClosedLoopJson(loops.closed, margins, deck.plant.units));
      out << "wrote " << closed_json << "\n";
    }
  }
  out << "wrote " << path << "\n";
  return 0;
}

}  // namespace adam::cli
