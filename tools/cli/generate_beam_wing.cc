// `adam generate beam-wing`: an aircraft-size modal model written by adam's own builder, so
// that large-model runs (root locus, p-k, closed loop, gusts) have a reproducible deck.
#include "tools/cli/generate_beam_wing.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "inputs/deck_writer.h"
#include "models/beam_wing.h"
#include "models/in_vacuo_modes.h"
#include "tools/cli/command_line.h"
#include "tools/cli/generate.h"

namespace adam::cli {
namespace {

constexpr const char* kDescription = R"(Writes a model deck for the Goland cantilever wing (models/beam_wing.h: strips of Theodorsen
sections on a finite-difference beam, C = beta K) projected on its lowest in-vacuo modes
(coordinates mode_1, mode_2, ..., unit generalized mass), with prescribed trailing-edge flaps
flap_1, flap_2, ... (root to tip) and a uniform vertical gust wg, and its GAF table as CSV
next to it. The deck has a Roger fit (lags 0.1, 0.3, 0.8), an ADAM Pade N4/D2 fit, a velocity
root locus with p-k, a flight control system feeding the tip's pitch rate back to one flap
through a third-order actuator 200 / (s + 200) x 400^2 / (s^2 + 560 s + 400^2) [rad/s], its
closed-loop flutter, releases
at 0.95 and 1.05 times the Roger flutter speed and a 1-cosine gust open and closed loop at
0.8 times it.)";

const std::vector<OptionSpec> kOptions = {
    {"--modes", "N", "in-vacuo modes kept [17]"},
    {"--strips", "N", "strips (nodes) of the beam, 2 N >= modes [40]"},
    {"--flaps", "N", "flaps of equal span between 0.4 L and the tip [3]"},
    {"--flap-edges", "LIST", "or the flaps' edges as fractions of the span, increasing, adjacent "
                             "flaps sharing an edge (N + 1 numbers, e.g. 0.4,0.6,0.8,1)"},
    {"--flap-hinge", "C", "hinge line, semichords from mid-chord [0.6]"},
    {"--no-gust", "", "leave out the gust column (and the gust responses)"},
    {"--damping", "BETA", "stiffness-proportional damping C = BETA K [s] [2e-4]"},
    {"--density", "RHO", "air density of the analyses [kg/m^3] [1.02]"},
    {"--k", "LIST", "reduced frequencies on the semichord (default 0 .. 3 in 18 values, then "
                    "steps of 1.3 x up to 1.2 b omega_max / v_min, so that p-k finds every "
                    "kept mode inside the table at every speed)"},
    {"--v-min", "V", "first velocity of the sweep [m/s] [60]"},
    {"--v-max", "V", "last velocity of the sweep [m/s] [220]"},
    {"--v-count", "N", "velocities in the sweep [161]"},
    {"--law-flap", "I", "the flap the control law drives, 1-based [the tip's]"},
    {"--rate-gain", "G", "the law: flap angle command = G x tip pitch rate [rad per rad/s] "
                         "[-0.02]; 0 leaves out the flight control system"},
    {"--roger-lags", "LIST", "Roger lags [0.1,0.3,0.8]"},
    {"--name", "TEXT", "the deck's name"},
    {"-o", "DECK.yaml", "where to write the deck (required); its folder gets the CSV too"},
};

constexpr double kFlapsFrom = 0.4;          // inboard edge of the default flaps [span]
// The actuator: a lag and a second-order servo [rad/s]. Its poles are distinct on purpose: a
// repeated pole (s + a)^3 is a Jordan block, whose eigenvalues split like the cube root of
// any perturbation once the loop is closed, and their tracking then needs many more points.
constexpr double kActuatorLag = 200.0;
constexpr double kServoFrequency = 400.0;
constexpr double kServoDamping = 0.7;
const std::vector<double> kDefaultReducedFrequencies = {0,   0.02, 0.05, 0.1, 0.15, 0.2,
                                                        0.3, 0.4,  0.5,  0.6, 0.7,  0.8,
                                                        1,   1.2,  1.5,  2,   2.5,  3};

// The default table: 0 .. 3, then a geometric tail to 1.2 times the highest reduced frequency
// that p-k needs, b omega_max / v_min (a mode outside the table has no p-k solution there),
// each value rounded to two significant digits.
std::vector<double> DefaultReducedFrequencies(double k_needed) {
  constexpr double kTailRatio = 1.3, kMargin = 1.2;
  std::vector<double> k = kDefaultReducedFrequencies;
  while (k.back() < kMargin * k_needed) {
    const double next = kTailRatio * k.back();
    const double scale = std::pow(10.0, 1.0 - std::floor(std::log10(next)));
    k.push_back(std::round(next * scale) / scale);   // 3.9, not 3.9000000000000004
  }
  return k;
}

int IntegerOption(const GivenOptions& args, const std::string& name, int fallback, int least) {
  const double value = args.number(name, fallback);
  if (value != std::floor(value) || value < least) {
    throw UsageError(name + " expects an integer >= " + std::to_string(least) + "; found " +
                     args.option(name).value_or(""));
  }
  return static_cast<int>(value);
}

std::vector<BeamWingFlap> Flaps(const GivenOptions& args) {
  std::vector<double> edges;
  if (const auto given = args.numbers("--flap-edges")) {
    edges = *given;
    if (edges.size() < 2) throw UsageError("--flap-edges expects at least two edges");
  } else {
    const int count = IntegerOption(args, "--flaps", 3, 0);
    if (count > 0) edges = LinearSweep(kFlapsFrom, 1.0, count + 1);
  }
  std::vector<BeamWingFlap> flaps;
  for (std::size_t i = 1; i < edges.size(); ++i) {
    if (!(edges[i - 1] >= 0.0 && edges[i] > edges[i - 1] && edges[i] <= 1.0)) {
      throw UsageError("--flap-edges expects increasing fractions of the span in [0, 1]");
    }
    flaps.push_back({edges[i - 1], edges[i]});
  }
  return flaps;
}

BeamWingParameters WingParameters(const GivenOptions& args, int modes) {
  BeamWingParameters p;
  p.num_strips = IntegerOption(args, "--strips", 40, 1);
  if (2 * p.num_strips < modes) {
    throw UsageError("--strips " + std::to_string(p.num_strips) + " has " +
                     std::to_string(2 * p.num_strips) + " coordinates, fewer than --modes " +
                     std::to_string(modes));
  }
  p.stiffness_damping_s = args.number("--damping", 2e-4);
  p.flap_hinge = args.number("--flap-hinge", p.flap_hinge);
  p.flaps = Flaps(args);
  p.gust = !args.has("--no-gust");
  return p;
}

// The wing on its lowest `modes` in-vacuo modes, and the row of the tip's pitch in those modes.
struct ModalWing {
  AeroelasticPlant plant;
  Eigen::VectorXd tip_pitch;   // theta_N per unit of each modal coordinate [rad]
};

// `k` empty: DefaultReducedFrequencies for the highest kept mode at v_min.
ModalWing MakeModalWing(const BeamWingParameters& p, int modes, std::vector<double> k,
                        double v_min) {
  if (k.empty()) {
    const AeroelasticPlant structure_only = MakeBeamWing(p, {0.0});
    const InVacuoModes in_vacuo = ComputeInVacuoModes(structure_only.structure, structure_only.units);
    k = DefaultReducedFrequencies(p.semichord_m * in_vacuo.frequencies_rad_s(modes - 1) / v_min);
  }
  const AeroelasticPlant wing = MakeBeamWing(p, k);
  const Eigen::MatrixXd shapes =
      ComputeInVacuoModes(wing.structure, wing.units).shapes.leftCols(modes);
  ModalWing modal{ProjectOnModes(wing, shapes), shapes.row(shapes.rows() - 1).transpose()};
  modal.plant.name = wing.name + ", " + std::to_string(modes) + " in-vacuo modes";
  return modal;
}

BlockSpec Block(const std::string& name, BlockSpec::Kind kind, double gain) {
  BlockSpec block;
  block.name = name;
  block.kind = kind;
  block.gain = gain;
  return block;
}

Segment OneBlockSegment(const std::string& name, SegmentKind kind, const std::string& input,
                        const std::string& output, BlockSpec block) {
  Segment segment;
  segment.name = name;
  segment.kind = kind;
  segment.inputs = {input};
  segment.connections = {{block.name + ".in", {{input, 1.0}}}};
  segment.outputs = {{output, {{block.name + ".out", 1.0}}}};
  segment.blocks = {std::move(block)};
  return segment;
}

// Tip pitch rate -> gain -> third-order actuator -> flap (the actuator's relative degree 3
// supplies the flap rate and acceleration the aerodynamics need, D_a = 0); pilot.cmd adds to
// the actuator command.
FlightControlSystem RateFeedback(const ModalWing& wing, const std::string& flap, double gain) {
  Segment sensors;
  sensors.name = "sensors";
  sensors.kind = SegmentKind::kSensor;
  sensors.measurements = {{"tip_pitch_rate", 1, wing.tip_pitch, "rad/s"}};
  BlockSpec servo = Block("servo", BlockSpec::Kind::kTransferFunction, 1.0);
  const double a = kActuatorLag, w = kServoFrequency, c = 2.0 * kServoDamping * w;
  servo.numerator = {a * w * w};
  servo.denominator = {1.0, a + c, a * c + w * w, a * w * w};   // (s + a)(s^2 + c s + w^2)
  FlightControlSystem fcs;
  fcs.external_inputs = {"pilot.cmd"};
  fcs.segments = {sensors,
                  OneBlockSegment("control", SegmentKind::kController, "tip_pitch_rate", "cmd",
                                  Block("k_rate", BlockSpec::Kind::kGain, gain)),
                  OneBlockSegment("actuator", SegmentKind::kActuator, "cmd", "angle", servo)};
  fcs.loop = {{"control.tip_pitch_rate", {{"sensors.tip_pitch_rate", 1.0}}},
              {"actuator.cmd", {{"control.cmd", 1.0}, {"pilot.cmd", 1.0}}},
              {"plant." + flap, {{"actuator.angle", 1.0}}}};
  return fcs;
}

// A time history at `fraction` of the Roger fit's (open- or closed-loop) flutter speed, output
// every 1 ms: long enough for several periods of the first bending mode (7.9 Hz).
SimulationSpec Simulation(const std::string& name, double fraction, double density,
                          bool closed_loop) {
  SimulationSpec s;
  s.name = name;
  s.fit = "roger";
  s.flutter_fraction = fraction;
  s.density = density;
  s.duration = 2.0;
  s.output_step = 1e-3;
  s.closed_loop = closed_loop;
  return s;
}

// Releases from the second mode (first torsion) below and above flutter, and a 1-cosine gust
// of 5 m/s over 10 semichords at 0.8 V_f, open and (with a law) closed loop.
std::vector<SimulationSpec> Simulations(const BeamWingParameters& p, double density,
                                        bool closed_loop) {
  std::vector<SimulationSpec> simulations;
  for (const auto& [name, fraction] : {std::pair{"below_flutter", 0.95}, {"above_flutter", 1.05}}) {
    SimulationSpec release = Simulation(name, fraction, density, false);
    release.initial_conditions = {{"mode_2", 0.01, 0.0}};
    simulations.push_back(release);
  }
  if (!p.gust) return simulations;
  GustSpec gust;
  gust.input = "wg";
  Excitation one_minus_cosine;
  one_minus_cosine.kind = ExcitationKind::kOneMinusCosine;
  one_minus_cosine.amplitude = 5.0;
  one_minus_cosine.start_s = 0.01;
  one_minus_cosine.gradient_length = 10.0 * p.semichord_m;
  gust.discrete = one_minus_cosine;
  SimulationSpec open = Simulation("gust_open_loop", 0.8, density, false);
  open.gusts = {gust};
  simulations.push_back(open);
  if (closed_loop) {
    SimulationSpec closed = Simulation("gust_closed_loop", 0.8, density, true);
    closed.gusts = {gust};
    simulations.push_back(closed);
  }
  return simulations;
}

std::vector<FitSpec> Fits(const GivenOptions& args) {
  FitSpec roger;
  roger.name = roger.kind = "roger";
  roger.lags = args.numbers("--roger-lags")
                   ? *args.numbers("--roger-lags")
                   : std::vector<double>{0.1, 0.3, 0.8};
  FitSpec pade;
  pade.name = pade.kind = "pade";
  return {roger, pade};
}

FlutterSpec Flutter(const GivenOptions& args, double density) {
  const double v_min = args.number("--v-min", 60.0), v_max = args.number("--v-max", 220.0);
  const int v_count = IntegerOption(args, "--v-count", 161, 2);
  if (!(v_min > 0.0 && v_max > v_min)) throw UsageError("--v-max must exceed --v-min > 0");
  FlutterSpec flutter;
  flutter.density = density;
  flutter.velocities = LinearSweep(v_min, v_max, v_count);
  return flutter;
}

int RunGenerateBeamWing(const GivenOptions& args) {
  const auto deck_path = args.option("-o");
  if (!deck_path) throw UsageError("generate beam-wing needs -o DECK.yaml");

  const int modes = IntegerOption(args, "--modes", 17, 1);
  const BeamWingParameters p = WingParameters(args, modes);
  const double density = args.number("--density", 1.02);
  if (!(density > 0.0)) throw UsageError("--density must be > 0");
  const std::vector<double> k = args.numbers("--k").value_or(std::vector<double>{});
  Deck deck;
  deck.fits = Fits(args);
  deck.flutter = Flutter(args, density);
  ModalWing wing = MakeModalWing(p, modes, k, deck.flutter->velocities.front());
  if (const auto name = args.option("--name")) wing.plant.name = *name;
  const double gain = args.number("--rate-gain", -0.02);
  const int flaps = static_cast<int>(p.flaps.size());
  const bool closed_loop = gain != 0.0 && flaps > 0;
  if (closed_loop) {
    const int law_flap = IntegerOption(args, "--law-flap", flaps, 1);
    if (law_flap > flaps) throw UsageError("--law-flap exceeds --flaps");
    deck.fcs = RateFeedback(wing, "flap_" + std::to_string(law_flap), gain);
    deck.closed_loop = ClosedLoopSpec{};
  }
  deck.simulations = Simulations(p, density, closed_loop);
  deck.plant = std::move(wing.plant);
  deck.outputs.hdf5 = std::filesystem::path(*deck_path).stem().string() + ".h5";
  WriteDeck(*deck_path, deck);
  std::cout << "adam: wrote " << *deck_path << " (" << deck.plant.name << ")\n";
  return 0;
}

}  // namespace

void AddGenerateBeamWingCommand(CommandLine& line, CLI::App* generate) {
  CLI::App* command = line.Add(generate, "beam-wing",
                               "a modal cantilever wing with flaps, a gust column and a flap law");
  command->footer(kDescription);
  const auto args = std::make_shared<GivenOptions>(command, kOptions);
  line.SetAction(command, [args](Verbosity) { return RunGenerateBeamWing(*args); });
}

}  // namespace adam::cli
