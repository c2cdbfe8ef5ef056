// adam's Python module (adam._adam; the package tools/python/adam wraps it): a deck read as
// the CLI reads it, its flutter analyses (velocity root locus of every fit, p-k on the table,
// open or closed loop) and its simulations, as numpy arrays. The numbers are the CLI's: the
// module calls the job's own steps (tools/cli/job_steps.h, simulation_job.h).
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "engine/errors.h"
#include "engine/simulator.h"
#include "inputs/deck.h"
#include "inputs/input_error.h"
#include "models/closed_loop_analysis.h"
#include "models/flight_control_system.h"
#include "tools/cli/console.h"
#include "tools/cli/job_steps.h"
#include "tools/cli/simulation_job.h"

namespace py = pybind11;

namespace adam::python {
namespace {

// Collects a simulation's samples: t [time], x (rows: samples), y.
class ArraySink : public OutputSink {
 public:
  void Append(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& y) override {
    t_.push_back(t);
    x_.push_back(x);
    y_.push_back(y);
  }
  py::dict ToDict(const StateSpace& system) const {
    py::dict result;
    result["t"] = Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(t_.data(), static_cast<Eigen::Index>(t_.size())));
    result["x"] = Stack(x_, system.num_states());
    result["y"] = Stack(y_, system.num_outputs());
    result["state_names"] = system.state_names;
    result["output_names"] = system.output_names;
    return result;
  }

 private:
  static Eigen::MatrixXd Stack(const std::vector<Eigen::VectorXd>& rows, int width) {
    Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), width);
    for (size_t i = 0; i < rows.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = rows[i];
    return m;
  }
  std::vector<double> t_;
  std::vector<Eigen::VectorXd> x_, y_;
};

py::dict ToDict(const StateSpace& system) {
  py::dict d;
  d["A"] = system.A;
  d["B"] = system.B;
  d["C"] = system.C;
  d["D"] = system.D;
  d["state_names"] = system.state_names;
  d["input_names"] = system.input_names;
  d["output_names"] = system.output_names;
  return d;
}

StateSpace FromDict(const py::dict& d) {
  StateSpace system;
  system.A = d["A"].cast<Eigen::MatrixXd>();
  system.B = d["B"].cast<Eigen::MatrixXd>();
  system.C = d["C"].cast<Eigen::MatrixXd>();
  system.D = d["D"].cast<Eigen::MatrixXd>();
  auto names = [&](const char* key, int count, const char* stem) {
    if (d.contains(key)) return d[key].cast<std::vector<std::string>>();
    std::vector<std::string> generated;
    for (int i = 0; i < count; ++i) generated.push_back(stem + std::to_string(i));
    return generated;
  };
  system.state_names = names("state_names", static_cast<int>(system.A.rows()), "x");
  system.input_names = names("input_names", static_cast<int>(system.B.cols()), "u");
  system.output_names = names("output_names", static_cast<int>(system.C.rows()), "y");
  system.CheckConsistent();
  return system;
}

py::dict ToDict(const Crossing& c) {
  py::dict d;
  d["kind"] = c.kind == Crossing::Kind::kFlutter ? "flutter" : "divergence";
  d["method"] = ToString(c.method);
  d["fit"] = c.fit;
  d["mode"] = c.mode;
  d["speed"] = c.speed;
  d["frequency_rad_s"] = c.frequency_rad_s;
  d["reduced_frequency"] = c.reduced_frequency;
  d["destabilizing"] = c.destabilizing;
  d["eigenvalue"] = c.eigenvalue;
  return d;
}

py::dict ToDict(const cli::FlutterRun& run) {
  py::dict loci;
  for (const VelocityRootLocus& locus : run.loci) {
    py::dict l;
    l["velocities"] = locus.velocities;
    l["eigenvalues"] = locus.eigenvalues;
    l["branch_names"] = locus.branch_names;
    l["density"] = locus.density;
    loci[py::str(locus.fit)] = l;
  }
  py::dict result;
  result["loci"] = loci;
  py::list crossings;
  for (const Crossing& c : run.crossings) crossings.append(ToDict(c));
  result["crossings"] = crossings;
  if (run.pk) {
    py::dict pk, modes;
    pk["velocities"] = run.pk->velocities;
    pk["density"] = run.pk->density;
    for (const PkModeTrack& track : run.pk->modes) {
      py::dict m;
      m["eigenvalues"] = track.eigenvalues;
      m["damping"] = track.damping;
      m["frequency_rad_s"] = track.frequency_rad_s;
      m["reduced_frequency"] = track.reduced_frequency;
      modes[py::str(track.mode)] = m;
    }
    pk["modes"] = modes;
    pk["warnings"] = run.pk->warnings;
    result["pk"] = pk;
  } else {
    result["pk"] = py::none();
  }
  return result;
}

// A deck with its fits made and, once asked for, its flutter results (open and closed loop),
// which simulations at a fraction of a flutter speed need. Not copyable: the fits point into
// the deck.
class DeckSession {
 public:
  explicit DeckSession(const std::string& path) : deck_(ReadDeck(path)) {
    for (const FitSpec& spec : deck_.fits) {
      std::vector<cli::JobFit> made = cli::MakeFit(deck_, spec);
      fits_.insert(fits_.end(), made.begin(), made.end());
    }
    if (deck_.fcs) builder_.emplace(deck_.plant.structure, *deck_.fcs);
  }
  DeckSession(const DeckSession&) = delete;
  DeckSession& operator=(const DeckSession&) = delete;

  const Deck& deck() const { return deck_; }

  std::vector<std::string> FitNames() const {
    std::vector<std::string> names;
    for (const cli::JobFit& fit : fits_) names.push_back(fit.named.name);
    return names;
  }

  std::vector<std::string> SimulationNames() const {
    std::vector<std::string> names;
    for (const SimulationSpec& spec : deck_.simulations) names.push_back(spec.name);
    return names;
  }

  const cli::FlutterRun& Flutter(bool closed_loop) {
    std::optional<cli::FlutterRun>& run = closed_loop ? closed_ : open_;
    if (run) return *run;
    if (!deck_.flutter) throw std::invalid_argument("the deck has no analyses.flutter");
    PlantClosure closure;
    if (closed_loop) closure = MakeClosure(RequireAnalogLoop("closed-loop flutter"));
    std::ostringstream notes;   // the job's notes and p-k warnings; the latter are in the result
    cli::Progress silent(nullptr);
    run = cli::RunFlutter(deck_, fits_, closure, notes, silent);
    return *run;
  }

  StateSpace System(const std::string& fit, double velocity, std::optional<double> density,
                    bool closed_loop) const {
    const FlightCondition condition{density ? *density : DefaultDensity(), velocity};
    const AeroFit& aero = cli::FindFit(fits_, fit).named.fit;
    if (!closed_loop) {
      return BuildAeroelasticStateSpace(deck_.plant.structure, deck_.plant.reference, aero,
                                        condition);
    }
    return BuildClosedLoop(deck_.plant, aero, RequireAnalogLoop("a closed-loop state space"),
                           condition);
  }

  // The deck's simulation `name` as `adam run` makes it (speed, fit, density, initial state,
  // CVODE options): the linear ones, open loop or closed by an analog FCS, from initial
  // conditions.
  py::dict Simulate(const std::string& name) {
    const SimulationSpec& spec = Find(name);
    RequireSimulatedHere(spec);
    const cli::FlutterRun& open = Flutter(false);
    static const std::vector<Crossing> none;
    const cli::FlutterRun* closed = spec.closed_loop ? &Flutter(true) : nullptr;
    const cli::AnalysedLoops loops{open.crossings, closed ? closed->crossings : none,
                                   builder_ ? &*builder_ : nullptr};
    const Crossing* flutter = nullptr;
    const double velocity = cli::SimulationSpeed(spec, loops, &flutter);
    const cli::JobFit& fit = cli::FindFit(fits_, flutter ? flutter->fit : spec.fit);
    const double density = spec.density > 0 ? spec.density : DefaultDensity();
    const StateSpace system = cli::LinearSystem(deck_, spec, fit, {density, velocity}, loops);
    ArraySink sink;
    SimulateLti(system, cli::InitialState(system, spec, spec.closed_loop ? "plant." : ""),
                nullptr, cli::ToSimulationOptions(spec), sink);
    py::dict result = sink.ToDict(system);
    result["velocity"] = velocity;
    result["density"] = density;
    result["fit"] = fit.named.name;
    return result;
  }

 private:
  const SimulationSpec& Find(const std::string& name) const {
    for (const SimulationSpec& spec : deck_.simulations) {
      if (spec.name == name) return spec;
    }
    std::string known;
    for (const std::string& n : SimulationNames()) known += (known.empty() ? "" : ", ") + n;
    throw py::key_error("no simulation '" + name + "' in the deck (it has: " + known + ")");
  }

  // Pilot inputs, gusts, noise, nonlinear elements and sampled-data loops are run by `adam run`
  // only; their histories are in the result file.
  void RequireSimulatedHere(const SimulationSpec& spec) const {
    const bool sampled = spec.closed_loop && builder_ && builder_->fcs().sampled_data();
    if (spec.inputs.empty() && spec.gusts.empty() && spec.sensor_noise.empty() &&
        spec.nonlinear.empty() && !sampled) {
      return;
    }
    throw std::invalid_argument(
        "simulation '" + spec.name + "' has pilot inputs, gusts, noise, nonlinear elements or "
        "a sampled-data loop; the module runs initial-condition responses of linear loops, "
        "`adam run` runs the rest (read /simulations/" + spec.name + " of its result file)");
  }

  const ClosedLoopBuilder& RequireAnalogLoop(const std::string& what) const {
    if (!builder_) throw std::invalid_argument(what + " needs a flight_control_system in the deck");
    if (builder_->fcs().sampled_data()) {
      throw std::invalid_argument(what + " of a sampled-data loop is computed by `adam run` "
                                  "(z-plane root locus) only");
    }
    return *builder_;
  }

  double DefaultDensity() const {
    if (!deck_.flutter) throw std::invalid_argument("no density given and the deck has no analyses.flutter");
    return deck_.flutter->density;
  }

  Deck deck_;
  std::vector<cli::JobFit> fits_;
  std::optional<ClosedLoopBuilder> builder_;
  std::optional<cli::FlutterRun> open_, closed_;
};

py::dict SimulateSystem(const py::dict& system_dict, const Eigen::VectorXd& x0, double t_final,
                        double output_step, double rtol, double atol,
                        const std::string& linear_solver) {
  const StateSpace system = FromDict(system_dict);
  SimulationOptions options;
  options.t_final = t_final;
  options.output_step = output_step;
  options.rtol = rtol;
  options.atol = atol;
  const auto kind = LinearSolverKindFromString(linear_solver);
  if (!kind) throw std::invalid_argument("linear_solver '" + linear_solver + "' is not one of auto, dense, klu, modal");
  options.linear_solver = *kind;
  ArraySink sink;
  SimulateLti(system, x0, nullptr, options, sink);
  return sink.ToDict(system);
}

}  // namespace
}  // namespace adam::python

PYBIND11_MODULE(_adam, m) {
  using adam::python::DeckSession;
  m.doc() = "adam: aeroservoelastic analysis (decks, flutter, simulations) as numpy arrays";
  m.attr("__version__") = ADAM_VERSION;
  py::register_exception<adam::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<adam::NumericalError>(m, "NumericalError", PyExc_ArithmeticError);

  py::class_<DeckSession>(m, "Deck", "A model deck read and validated as `adam run` reads it; "
                                     "its fits are made on reading.")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("name", [](const DeckSession& s) { return s.deck().plant.name; })
      .def_property_readonly("path", [](const DeckSession& s) { return s.deck().path; })
      .def_property_readonly("units", [](const DeckSession& s) {
        const adam::UnitSystem& u = s.deck().plant.units;
        return py::dict(py::arg("length") = u.length, py::arg("mass") = u.mass,
                        py::arg("time") = u.time, py::arg("force") = u.force,
                        py::arg("velocity") = u.velocity(), py::arg("density") = u.density());
      })
      .def_property_readonly("coordinates",
                             [](const DeckSession& s) { return s.deck().plant.structure.coordinates; })
      .def_property_readonly("semichord",
                             [](const DeckSession& s) { return s.deck().plant.reference.semichord; })
      .def_property_readonly("fits", &DeckSession::FitNames)
      .def_property_readonly("simulations", &DeckSession::SimulationNames)
      .def_property_readonly("has_flight_control_system",
                             [](const DeckSession& s) { return s.deck().fcs.has_value(); })
      .def("flutter", [](DeckSession& s, bool closed_loop) {
             return adam::python::ToDict(s.Flutter(closed_loop));
           }, py::arg("closed_loop") = false,
           "The velocity root locus of every fit and p-k on the table (as analyses.flutter "
           "asks), open loop or closed by the deck's analog FCS: {'loci': {fit: {'velocities', "
           "'eigenvalues' (branches x speeds, s [1/time]), 'branch_names', 'density'}}, 'pk': "
           "{'velocities', 'modes': {mode: {'eigenvalues', 'damping' (g = 2 Re s / |Im s|), "
           "'frequency_rad_s', 'reduced_frequency'}}} or None, 'crossings': [dict]}")
      .def("state_space", [](const DeckSession& s, const std::string& fit, double velocity,
                             std::optional<double> density, bool closed_loop) {
             return adam::python::ToDict(s.System(fit, velocity, density, closed_loop));
           }, py::arg("fit"), py::arg("velocity"), py::arg("density") = py::none(),
           py::arg("closed_loop") = false,
           "A, B, C, D and the state, input and output names at a speed [length/time] and a "
           "density (default: the flutter density) [mass/length^3]")
      .def("simulate", &DeckSession::Simulate, py::arg("name"),
           "The deck's simulation `name` as `adam run` makes it: {'t', 'x', 'y', 'state_names', "
           "'output_names', 'velocity', 'density', 'fit'}");

  m.def("simulate", &adam::python::SimulateSystem, py::arg("system"), py::arg("x0"),
        py::arg("t_final"), py::arg("output_step") = 1e-3, py::arg("rtol") = 1e-8,
        py::arg("atol") = 1e-10, py::arg("linear_solver") = "auto",
        "CVODE on dx/dt = A x, y = C x from x0 (system: a dict with 'A', 'B', 'C', 'D'): "
        "{'t', 'x', 'y', 'state_names', 'output_names'}");
}
