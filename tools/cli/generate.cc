// `adam generate typical-section`: Theodorsen typical-section decks (2-DOF pitch-plunge or
// 3-DOF with a trailing-edge flap), the way the shipped models are made.
#include "tools/cli/generate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "inputs/deck_writer.h"
#include "models/typical_section.h"
#include "tools/cli/command_line.h"
#include "inputs/matrix_source.h"
#include "tools/cli/generate_beam_wing.h"
#include "tools/cli/generate_nastran.h"

namespace adam::cli {
namespace {

constexpr const char* kDescription = R"(Writes a model deck for a typical section with Theodorsen aerodynamics (M q'' + K q =
q_dyn b^2 Qhat(ik) q, q = {h/b, alpha[, beta]}) and its GAF table as CSV next to it, with a
Roger fit (lags 0.1, 0.3, 0.8), an ADAM Pade N4/D2 fit, a velocity root locus with p-k, and
time histories at 0.95 and 1.05 times the Pade flutter speed. Defaults: the preset's values.)";

const std::vector<OptionSpec> kOptions = {
    {"--preset", "NAME", "hodges-pierce (2-DOF, case TS-HP) or flap-3dof (FL-3)"},
    {"--circulation", "KIND", "exact (Bessel functions) or jones (R.T. Jones' two-lag form)"},
    {"--flap", "", "3-DOF with a trailing-edge flap"},
    {"--no-flap", "", "2-DOF"},
    {"--semichord", "B", "b [m]"},
    {"--density", "RHO", "air density [kg/m^3], also defines mu"},
    {"--mu", "MU", "mass ratio m/(pi rho b^2)"},
    {"--a", "A", "elastic axis aft of mid-chord [semichords]"},
    {"--c", "C", "flap hinge aft of mid-chord [semichords]"},
    {"--x-alpha", "X", "CG aft of the elastic axis [semichords]"},
    {"--r-alpha2", "R2", "pitch radius of gyration^2 [semichords^2]"},
    {"--x-beta", "X", "flap CG aft of the hinge [semichords]"},
    {"--r-beta2", "R2", "flap radius of gyration^2 [semichords^2]"},
    {"--hinge-drive", "",
     "3-DOF: the flap's hinge spring is anchored to an actuator angle d = \"flap_drive\" (a "
     "control input, K_sc = -K_beta)"},
    {"--le-flap", "E", "2-DOF: a prescribed leading-edge flap \"le_flap\" hinged at E"},
    {"--te-flap", "C", "2-DOF: a prescribed trailing-edge flap \"te_flap\" hinged at C"},
    {"--gust", "",
     "a gust column \"wg\" (the gust angle w_g / V at the leading edge, Sears' function), with "
     "a 1-cosine gust, Dryden turbulence and a CS/FAR 25.341 gradient-length sweep at 0.8 x "
     "the Pade flutter speed"},
    {"--omega-h", "W", "uncoupled plunge frequency [rad/s]"},
    {"--omega-alpha", "W", "uncoupled pitch frequency [rad/s]"},
    {"--omega-beta", "W", "uncoupled flap frequency [rad/s]"},
    {"--k", "LIST", "reduced frequencies, comma separated (default 0 .. 3, 18 values)"},
    {"--v-min", "V",
     "bottom of the velocity sweep [m/s] (default 1.25 b omega_max / k_max, where every "
     "mode's k = b omega / V is inside the table, as p-k needs)"},
    {"--v-max", "V", "top of the velocity sweep [m/s] (default 4 b omega_alpha)"},
    {"--v-count", "N", "velocities in the sweep (default 200)"},
    {"--roger-lags", "LIST", "Roger lags (default 0.1,0.3,0.8)"},
    {"--name", "TEXT", "the deck's name"},
    {"-o", "DECK.yaml", "where to write the deck (required)"},
};

const std::vector<double> kDefaultReducedFrequencies = {0,   0.02, 0.05, 0.1, 0.15, 0.2,
                                                        0.3, 0.4,  0.5,  0.6, 0.7,  0.8,
                                                        1,   1.2,  1.5,  2,   2.5,  3};

TypicalSectionParameters Preset(const std::string& name) {
  if (name == "hodges-pierce") return HodgesPierceSection();
  if (name == "flap-3dof") return FlapSection();
  throw UsageError("--preset expects hodges-pierce or flap-3dof; found '" + name + "'");
}

void ApplyOverrides(const GivenOptions& args, TypicalSectionParameters& p) {
  if (args.has("--flap")) p.with_flap = true;
  if (args.has("--no-flap")) p.with_flap = false;
  if (args.has("--hinge-drive")) p.hinge_drive = true;
  if (args.has("--gust")) p.gust = true;
  if (args.has("--le-flap")) p.le_flap = true;
  if (args.has("--te-flap")) p.te_flap = true;
  const std::map<std::string, double*> numbers = {
      {"--semichord", &p.semichord},   {"--density", &p.reference_density},
      {"--mu", &p.mass_ratio},         {"--a", &p.a},
      {"--c", &p.c},                   {"--x-alpha", &p.x_alpha},
      {"--r-alpha2", &p.r_alpha_squared}, {"--x-beta", &p.x_beta},
      {"--r-beta2", &p.r_beta_squared},   {"--omega-h", &p.omega_h},
      {"--omega-alpha", &p.omega_alpha},  {"--omega-beta", &p.omega_beta},
      {"--le-flap", &p.le_hinge},         {"--te-flap", &p.te_hinge}};
  for (const auto& [option, field] : numbers) *field = args.number(option, *field);
  if (const auto kind = args.option("--circulation")) {
    if (*kind == "exact") {
      p.circulation = CirculationModel::kExact;
    } else if (*kind == "jones") {
      p.circulation = CirculationModel::kJones;
    } else {
      throw UsageError("--circulation expects exact or jones; found '" + *kind + "'");
    }
  }
}

SimulationSpec PitchReleaseAt(const std::string& name, double fraction,
                              const TypicalSectionParameters& p) {
  SimulationSpec s;
  s.name = name;
  s.fit = "pade";
  s.flutter_fraction = fraction;
  s.density = p.reference_density;
  const double period = 2.0 * M_PI / p.omega_alpha;
  s.duration = 15.0 * period;  // long enough for matrix-pencil growth rates to settle
  s.output_step = period / 200.0;
  s.initial_conditions.push_back({"alpha", M_PI / 180.0, 0.0});  // 1 deg nose up
  return s;
}

// SI like the generator: a gust response at 0.8 V_f of each kind the deck offers. The 1-cosine
// gust is 20 semichords long at 5 m/s; the turbulence is MIL-HDBK-1797's Dryden at
// L_w = 762 m (2500 ft) and sigma_w = 1 m/s; the sweep spans CS/FAR 25.341's 30 to 350 ft with
// U_ds = 17.07 m/s (56 ft/s) at H_ref = 350 ft.
SimulationSpec GustCase(const std::string& name, const TypicalSectionParameters& p,
                        double periods, double samples_per_period) {
  SimulationSpec s;
  s.name = name;
  s.fit = "pade";
  s.flutter_fraction = 0.8;
  s.density = p.reference_density;
  const double period = 2.0 * M_PI / p.omega_alpha;
  s.duration = periods * period;
  s.output_step = period / samples_per_period;
  return s;
}

std::vector<SimulationSpec> GustSimulations(const TypicalSectionParameters& p) {
  SimulationSpec discrete = GustCase("gust_one_minus_cosine", p, 20.0, 40.0);
  Excitation gust;
  gust.kind = ExcitationKind::kOneMinusCosine;
  gust.amplitude = 5.0;
  gust.start_s = 0.01;
  gust.gradient_length = 20.0 * p.semichord;
  GustSpec one;
  one.input = "wg";
  one.discrete = gust;
  discrete.gusts = {one};
  // 3000 pitch periods hold about 40 correlation times L_w / V of the turbulence, so that its
  // rms comes out within about 10 %; the faster responses converge sooner.
  SimulationSpec turbulence = GustCase("gust_dryden", p, 3000.0, 10.0);
  GustSpec dryden;
  dryden.input = "wg";
  dryden.turbulence = TurbulenceModel::kDryden;
  dryden.sigma = 1.0;
  dryden.length_scale = 762.0;
  dryden.seed = 1;
  turbulence.gusts = {dryden};
  return {discrete, turbulence};
}

GustSweepSpec GustSweep(const TypicalSectionParameters& p) {
  GustSweepSpec sweep;
  sweep.simulation = GustCase("cs25_341", p, 40.0, 40.0);
  sweep.input = "wg";
  sweep.gradient_lengths = LinearSweep(9.144, 106.68, 12);
  sweep.reference_velocity = 17.07;
  sweep.reference_gradient_length = 106.68;
  return sweep;
}

// The velocities of the sweep: --v-min to --v-max, --v-count of them. p-k needs Q at
// k = b omega / V for every mode: by default the sweep starts where the stiffest uncoupled
// mode's reduced frequency is inside the table.
std::vector<double> Velocities(const GivenOptions& args, const TypicalSectionParameters& p,
                               const std::vector<double>& k) {
  const double omega_max = std::max({p.omega_h, p.omega_alpha, p.with_flap ? p.omega_beta : 0.0});
  const double v_min = args.number("--v-min", 1.25 * p.semichord * omega_max / k.back());
  const double v_max = args.number("--v-max", 4.0 * p.semichord * p.omega_alpha);
  const double v_count = args.number("--v-count", 200);
  if (!(v_count >= 2 && v_count == std::floor(v_count))) {
    throw UsageError("--v-count must be an integer >= 2");
  }
  if (!(v_min > 0.0)) throw UsageError("--v-min must be > 0");
  if (v_min >= v_max) {
    throw UsageError("--v-max must exceed " + FormatRoundTrip(v_min) + " (the sweep's first speed)");
  }
  return LinearSweep(v_min, v_max, static_cast<int>(v_count));
}

int RunTypicalSection(const GivenOptions& args) {
  const std::string deck_path = args.option("-o").value_or("");
  if (deck_path.empty()) throw UsageError("generate typical-section needs -o DECK.yaml");

  TypicalSectionParameters p = Preset(args.option("--preset").value_or("hodges-pierce"));
  ApplyOverrides(args, p);
  const std::vector<double> k = args.numbers("--k").value_or(kDefaultReducedFrequencies);
  AeroelasticPlant plant = MakeTypicalSection(p, k);
  if (const auto name = args.option("--name")) plant.name = *name;

  FitSpec roger;
  roger.name = roger.kind = "roger";
  roger.lags = args.numbers("--roger-lags").value_or(std::vector<double>{0.1, 0.3, 0.8});
  FitSpec pade;
  pade.name = pade.kind = "pade";

  FlutterSpec flutter;
  flutter.density = p.reference_density;
  flutter.velocities = Velocities(args, p, k);

  Deck deck;
  deck.plant = plant;
  deck.fits = {roger, pade};
  deck.flutter = flutter;
  deck.simulations = {PitchReleaseAt("below_flutter", 0.95, p),
                      PitchReleaseAt("above_flutter", 1.05, p)};
  if (p.gust) {
    for (SimulationSpec& gust : GustSimulations(p)) deck.simulations.push_back(std::move(gust));
    deck.gust_sweeps = {GustSweep(p)};
  }
  const std::filesystem::path stem = std::filesystem::path(deck_path).stem();
  deck.outputs.hdf5 = stem.string() + ".h5";
  WriteDeck(deck_path, deck);
  std::cout << "adam: wrote " << deck_path << " (" << plant.name << ")\n";
  return 0;
}

}  // namespace

std::vector<double> LinearSweep(double from, double to, int count) {
  std::vector<double> v(count);
  for (int i = 0; i < count; ++i) v[i] = from + (to - from) * i / (count - 1);
  return v;
}

void AddGenerateCommands(CommandLine& line) {
  CLI::App* generate =
      line.Add(nullptr, "generate", "write a model deck (typical-section, beam-wing, nastran)");
  generate->require_subcommand(1);
  CLI::App* section = line.Add(generate, "typical-section",
                               "a Theodorsen typical-section deck (2-DOF or 3-DOF with a flap)");
  section->footer(kDescription);
  const auto args = std::make_shared<GivenOptions>(section, kOptions);
  line.SetAction(section, [args](Verbosity) { return RunTypicalSection(*args); });
  AddGenerateBeamWingCommand(line, generate);
  AddGenerateNastranCommand(line, generate);
}

}  // namespace adam::cli
