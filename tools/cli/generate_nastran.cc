// `adam generate nastran`: a deck over a Nastran SOL 145 run's own files, so that a Nastran user
// gets a flutter table in two commands (generate, then run).
#include "tools/cli/generate_nastran.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "inputs/matrix_source.h"
#include "inputs/nastran_f06.h"
#include "inputs/op4.h"
#include "tools/cli/command_line.h"

namespace adam::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDescription = R"(Writes a deck that reads a Nastran flutter model (SOL 145) from its own files: the structure
from the f06's REAL EIGENVALUES table (generalized masses and stiffnesses, modes named with
their frequencies), the tables from QHH in the OP4 file (DMAP: OUTPUT4 QHH//-1/11), with
aerodynamics convention: nastran (k = omega (REFC/2) / V, force q_dyn QHH u) and Q(0) taken
from the lowest k. It adds one Roger fit per Mach and a flutter analysis with p-k, so that
`adam run DECK.yaml` prints the flutter table. Numbers are in the model's units (--units).)";

const std::vector<OptionSpec> kOptions = {
    {"--op4", "FILE", "OP4 file holding QHH once per (Mach, k) pair (required)"},
    {"--f06", "FILE", "f06 file with the REAL EIGENVALUES table (required)"},
    {"--refc", "C", "REFC of the AERO entry [length] (required)"},
    {"--mach", "LIST",
     "Mach numbers (the MKAERO1 Mach list), comma separated; without --mach and --k, the "
     "MKAERO1 entries echoed in the f06 give the pairs (every Mach with every k, entry by entry)"},
    {"--k", "LIST", "reduced frequencies, comma separated (with --mach)"},
    {"--order", "ORDER",
     "how QHH's matrices follow each other: mach-major (each Mach with all its k, the default) "
     "or k-major (each k with all its Machs); written into the deck as mach_k"},
    {"--qhh", "NAME", "the matrix name (default QHH)"},
    {"--modes", "A:B",
     "the modes to take (default all of the f06's table); QHH must hold them, first; its further "
     "coordinates (extra points) become control surfaces extra_point_1, ... (prescribed inputs, "
     "no structural coupling)"},
    {"--units", "NAME", "the deck's units (default in-lbf-s)"},
    {"--density", "RHO", "air density of the flutter analysis [mass/length^3] (required)"},
    {"--v-min", "V",
     "bottom of the velocity sweep [length/time] (default where every mode's k = (REFC/2) "
     "omega / V is inside the table)"},
    {"--v-max", "V", "top of the velocity sweep [length/time] (required)"},
    {"--v-count", "N", "velocities in the sweep (default 100)"},
    {"--roger-lags", "LIST", "Roger lags (default 0.1,0.3,0.8)"},
    {"--name", "TEXT", "the deck's name (default the f06's stem)"},
    {"-o", "DECK.yaml", "where to write the deck (required); the files are referenced relative to it"},
};

std::string Required(const GivenOptions& args, const std::string& option) {
  const std::optional<std::string> value = args.option(option);
  if (!value) throw UsageError("generate nastran needs " + option);
  return *value;
}

std::string List(const std::vector<double>& values) {
  std::string text;
  for (double value : values) text += (text.empty() ? "" : ", ") + FormatRoundTrip(value);
  return "[" + text + "]";
}

// The (Mach, k) of each QHH matrix in file order.
std::vector<std::pair<double, double>> MachKPairs(const std::vector<double>& machs,
                                                  const std::vector<double>& ks,
                                                  const std::string& order) {
  if (order != "mach-major" && order != "k-major") {
    throw UsageError("--order expects mach-major or k-major; found '" + order + "'");
  }
  std::vector<std::pair<double, double>> pairs;
  for (size_t outer = 0; outer < (order == "mach-major" ? machs.size() : ks.size()); ++outer) {
    for (size_t inner = 0; inner < (order == "mach-major" ? ks.size() : machs.size()); ++inner) {
      pairs.push_back(order == "mach-major" ? std::make_pair(machs[outer], ks[inner])
                                            : std::make_pair(machs[inner], ks[outer]));
    }
  }
  return pairs;
}

// From --mach and --k, or else from the f06's MKAERO1 echo.
std::vector<std::pair<double, double>> ListedPairs(const GivenOptions& args,
                                                   const std::string& f06) {
  if (args.has("--mach") || args.has("--k")) {
    Required(args, "--mach");
    Required(args, "--k");
    return MachKPairs(*args.numbers("--mach"), *args.numbers("--k"),
                      args.option("--order").value_or("mach-major"));
  }
  if (args.has("--order")) throw UsageError("--order needs --mach and --k");
  std::vector<std::pair<double, double>> pairs = ReadF06MkaeroPairs(f06, {"--f06", "MKAERO1"});
  if (pairs.empty()) {
    throw UsageError("'" + f06 + "' echoes no MKAERO1 entry (ECHO = NONE?): give --mach and --k");
  }
  return pairs;
}

std::vector<NastranMode> SelectModes(const std::vector<NastranMode>& table,
                                     const std::optional<std::string>& range, int* first,
                                     int* last) {
  *first = table.front().mode;
  *last = table.back().mode;
  if (range) {
    char colon = 0;
    std::istringstream in(*range);
    if (!(in >> *first >> colon >> *last) || colon != ':' || !in.eof() || *first < 1 ||
        *last < *first) {
      throw UsageError("--modes expects A:B with 1 <= A <= B; found '" + *range + "'");
    }
  }
  std::vector<NastranMode> modes;
  for (const NastranMode& mode : table) {
    if (mode.mode >= *first && mode.mode <= *last) modes.push_back(mode);
  }
  if (static_cast<int>(modes.size()) != *last - *first + 1) {
    throw UsageError("--modes " + std::to_string(*first) + ":" + std::to_string(*last) +
                     ": the f06 table holds modes " + std::to_string(table.front().mode) + ".." +
                     std::to_string(table.back().mode));
  }
  return modes;
}

// The file as the deck refers to it: relative to the deck's folder.
std::string RelativeTo(const fs::path& deck, const std::string& file) {
  const fs::path folder = fs::absolute(deck).parent_path();
  return fs::relative(fs::absolute(file), folder).generic_string();
}

int RunGenerateNastran(const GivenOptions& args) {
  const fs::path deck_path = Required(args, "-o");
  const std::string op4 = Required(args, "--op4"), f06 = Required(args, "--f06");
  const double refc = args.number("--refc", 0.0);
  const double density = args.number("--density", 0.0);
  const double v_max = args.number("--v-max", 0.0);
  const int v_count = static_cast<int>(args.number("--v-count", 100));
  if (refc <= 0.0 || density <= 0.0 || v_max <= 0.0 || v_count < 2) {
    throw UsageError("generate nastran needs --refc, --density and --v-max > 0 and --v-count "
                     ">= 2");
  }
  const std::string qhh = args.option("--qhh").value_or("QHH");
  const std::vector<std::pair<double, double>> pairs = ListedPairs(args, f06);
  std::vector<double> machs, ks;
  for (const auto& [mach, k] : pairs) {
    if (std::find(machs.begin(), machs.end(), mach) == machs.end()) machs.push_back(mach);
    if (std::find(ks.begin(), ks.end(), k) == ks.end()) ks.push_back(k);
  }

  // Read both files now, so that a count or size that does not fit fails here, not in run.
  const std::vector<NastranMode> table = ReadF06RealEigenvalues(f06, {"--f06", "structure"});
  int first = 0, last = 0;
  const std::vector<NastranMode> modes = SelectModes(table, args.option("--modes"), &first, &last);
  const std::vector<op4::Matrix> matrices =
      SelectOp4Matrices(ReadOp4(op4, {"--op4", "QHH"}), qhh, op4, {"--op4", "QHH"});
  if (matrices.size() != pairs.size()) {
    throw UsageError("the (Mach, k) list gives " + std::to_string(pairs.size()) +
                     " (Mach, k) pairs but '" + op4 + "' holds " + std::to_string(matrices.size()) +
                     " matrices " + qhh);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(modes.size());
  if (matrices[0].values.rows() < n || matrices[0].values.cols() != matrices[0].values.rows()) {
    throw UsageError(qhh + " in '" + op4 + "' is " + std::to_string(matrices[0].values.rows()) +
                     "x" + std::to_string(matrices[0].values.cols()) + "; " +
                     std::to_string(n) + " modes need a square matrix of at least that size");
  }
  // The h-set's coordinates after the modes are extra points: prescribed inputs of the deck.
  std::string extra_points;
  for (Eigen::Index e = 1; e <= matrices[0].values.rows() - n; ++e) {
    extra_points += (extra_points.empty() ? "" : ", ") + std::string("extra_point_") +
                    std::to_string(e);
  }

  // p-k needs Q at k = (REFC/2) omega / V for every mode: start where the highest mode's k is
  // inside the table.
  const double omega_max = modes.back().radians;
  const double k_max = *std::max_element(ks.begin(), ks.end());
  const double v_min = args.number("--v-min", 1.25 * 0.5 * refc * omega_max / k_max);
  if (!(v_min > 0.0)) throw UsageError("--v-min must be > 0");
  if (v_min >= v_max) throw UsageError("--v-max must exceed " + FormatRoundTrip(v_min));

  const std::vector<double> lags =
      args.numbers("--roger-lags").value_or(std::vector<double>{0.1, 0.3, 0.8});
  std::ostringstream deck;
  deck << "adam_deck: 1\n"
       << "name: " << args.option("--name").value_or(fs::path(f06).stem().string()) << "\n"
       << "units: " << args.option("--units").value_or("in-lbf-s") << "\n"
       << "structure:\n"
       << "  nastran_f06: " << RelativeTo(deck_path, f06) << "\n"
       << "  modes: [" << first << ", " << last << "]\n"
       << (extra_points.empty() ? "" : "  control_surfaces: [" + extra_points + "]\n")
       << "aerodynamics:\n"
       << "  convention: nastran\n"
       << "  reference_chord: " << FormatRoundTrip(refc) << "\n"
       << "  tables:\n";
  std::string mach_k;
  for (const auto& [mach, k] : pairs) {
    mach_k += (mach_k.empty() ? "" : ", ") + List({mach, k});
  }
  std::vector<double> sorted = machs;
  std::sort(sorted.begin(), sorted.end());
  for (double mach : sorted) {
    deck << "    - mach: " << FormatRoundTrip(mach) << "\n"
         << "      Q: {op4: " << RelativeTo(deck_path, op4) << ", matrix: " << qhh
         << ", mach_k: [" << mach_k << "]}\n";
  }
  deck << "fits:\n";
  for (double mach : sorted) {
    deck << "  - {name: roger_mach_" << FormatRoundTrip(mach) << ", kind: roger, mach: "
         << FormatRoundTrip(mach) << ", lags: " << List(lags) << "}\n";
  }
  deck << "analyses:\n"
       << "  flutter:\n"
       << "    density: " << FormatRoundTrip(density) << "\n"
       << "    velocities: {from: " << FormatRoundTrip(v_min) << ", to: " << FormatRoundTrip(v_max)
       << ", count: " << v_count << "}\n"
       << "    pk: true\n"
       << "outputs: {hdf5: " << deck_path.stem().string() << ".h5}\n";
  std::ofstream out(deck_path);
  out << deck.str();
  out.close();
  if (!out) throw std::runtime_error("cannot write the deck '" + deck_path.string() + "'");
  std::cout << "adam: wrote " << deck_path.string() << " (" << n << " modes, " << sorted.size()
            << " Mach tables of " << ks.size() << " k)\n";
  return 0;
}

}  // namespace

void AddGenerateNastranCommand(CommandLine& line, CLI::App* generate) {
  CLI::App* nastran =
      line.Add(generate, "nastran", "a deck over a Nastran SOL 145 run's OP4 and f06 files");
  nastran->footer(kDescription);
  const auto args = std::make_shared<GivenOptions>(nastran, kOptions);
  line.SetAction(nastran, [args](Verbosity) { return RunGenerateNastran(*args); });
}

}  // namespace adam::cli
