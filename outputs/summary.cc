#include "outputs/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "outputs/output_units.h"

namespace adam {
namespace {

constexpr char kPk[] = "p-k";

const char* KindName(Crossing::Kind kind) {
  return kind == Crossing::Kind::kFlutter ? "flutter" : "divergence";
}

const char* DirectionName(const Crossing& c) {
  return c.destabilizing ? "destabilizing" : "stabilizing";
}

double FrequencyHz(const Crossing& c) { return c.frequency_rad_s / kTwoPi; }

// printf-style formatting of one number, for fixed-width table cells.
std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// ---- JSON ----------------------------------------------------------------------------------

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof(escaped), "\\u%04x", c);
          out += escaped;
        } else {
          out += ch;  // UTF-8 passes through unchanged
        }
    }
  }
  return out + "\"";
}

std::string JsonStringOrNull(const std::string& s) { return s.empty() ? "null" : JsonString(s); }

// 17 significant digits round-trip every double; JSON has no NaN or infinity.
std::string JsonNumber(double value) {
  return std::isfinite(value) ? Format("%.17g", value) : "null";
}

// ---- fit summary ---------------------------------------------------------------------------

struct WorstElement {
  double value = 0.0;
  Eigen::Index row = 0, col = 0;
};

WorstElement Worst(const Eigen::MatrixXd& errors) {
  WorstElement worst;
  if (errors.size() > 0) worst.value = errors.maxCoeff(&worst.row, &worst.col);
  return worst;
}

std::string Describe(const WorstElement& worst) {
  std::ostringstream out;
  out << Format("%.3e", worst.value) << " (" << worst.row << "," << worst.col << ")";
  return out.str();
}

}  // namespace

std::vector<CrossingComparison> CompareMethods(const std::vector<Crossing>& crossings) {
  std::vector<CrossingComparison> comparisons;
  for (const Crossing& rl : crossings) {
    if (rl.method == kPk) continue;
    CrossingComparison comparison;
    comparison.root_locus = &rl;
    for (const Crossing& pk : crossings) {
      if (pk.method != kPk || pk.kind != rl.kind) continue;
      if (comparison.pk == nullptr ||
          std::abs(pk.speed - rl.speed) < std::abs(comparison.pk->speed - rl.speed)) {
        comparison.pk = &pk;
      }
    }
    if (comparison.pk != nullptr) {
      comparison.speed_difference_percent =
          100.0 * (rl.speed - comparison.pk->speed) / comparison.pk->speed;
    }
    comparisons.push_back(comparison);
  }
  return comparisons;
}

std::string FormatCrossingTable(const std::vector<Crossing>& crossings, const UnitSystem& units) {
  const std::string v_unit = "[" + units.velocity() + "]";
  const std::string f_unit = "[" + FrequencyHzUnit(units) + "]";
  // Name columns as wide as their longest entry, so long mode or fit names keep the columns.
  size_t fit_width = 12, mode_width = 12;
  for (const Crossing& c : crossings) {
    fit_width = std::max(fit_width, c.fit.size() + 2);
    mode_width = std::max(mode_width, c.mode.size() + 2);
  }
  const int fw = static_cast<int>(fit_width), mw = static_cast<int>(mode_width);
  std::ostringstream out;
  out << std::left << std::setw(11) << "kind" << std::setw(fw) << "fit" << std::setw(mw)
      << "mode" << std::setw(14) << "direction" << std::right << std::setw(16)
      << "root-locus V" << std::setw(12) << "f" << std::setw(16) << "p-k V" << std::setw(12)
      << "f" << std::setw(10) << "dV" << "\n"
      << std::setw(11 + fw + mw + 14 + 16) << v_unit << std::setw(12) << f_unit << std::setw(16) << v_unit
      << std::setw(12) << f_unit << std::setw(10) << "[%]" << "\n";
  auto write_row = [&](const Crossing& c, const Crossing* rl, const Crossing* pk,
                       const std::string& difference) {
    out << std::left << std::setw(11) << KindName(c.kind) << std::setw(fw)
        << (rl != nullptr ? rl->fit : "-") << std::setw(mw) << c.mode << std::setw(14)
        << DirectionName(c) << std::right << std::setw(16)
        << (rl != nullptr ? Format("%.4f", rl->speed) : "-") << std::setw(12)
        << (rl != nullptr ? Format("%.4f", FrequencyHz(*rl)) : "-") << std::setw(16)
        << (pk != nullptr ? Format("%.4f", pk->speed) : "-") << std::setw(12)
        << (pk != nullptr ? Format("%.4f", FrequencyHz(*pk)) : "-") << std::setw(10)
        << difference << "\n";
  };
  const std::vector<CrossingComparison> comparisons = CompareMethods(crossings);
  for (const CrossingComparison& c : comparisons) {
    write_row(*c.root_locus, c.root_locus, c.pk,
              c.pk != nullptr ? Format("%+.3f", c.speed_difference_percent) : "-");
  }
  for (const Crossing& pk : crossings) {
    if (pk.method != kPk) continue;
    bool matched = false;
    for (const CrossingComparison& c : comparisons) matched = matched || c.pk == &pk;
    if (!matched) write_row(pk, nullptr, &pk, "-");
  }
  if (crossings.empty()) out << "(no flutter or divergence crossing in the velocity range)\n";
  return out.str();
}

std::string FormatFitSummary(const std::vector<NamedFit>& fits) {
  std::ostringstream out;
  out << std::left << std::setw(16) << "fit" << std::setw(7) << "kind" << std::setw(18)
      << "k range" << std::setw(26) << "max err / max||Q|| (i,j)" << std::setw(26)
      << "rms err / max||Q|| (i,j)" << "max err / max|Q_ij| (i,j)\n";
  for (const NamedFit& named : fits) {
    std::visit(
        [&](const auto& fit) {
          const FitErrors& e = fit.errors;
          out << std::left << std::setw(16) << named.name << std::setw(7) << FitKindName(named.fit)
              << std::setw(18)
              << ("[" + Format("%g", fit.k_min) + ", " + Format("%g", fit.k_max) + "]")
              << std::setw(26) << Describe(Worst(e.max_relative_to_norm)) << std::setw(26)
              << Describe(Worst(e.rms_relative_to_norm))
              << Describe(Worst(e.max_relative_to_element)) << "\n";
        },
        named.fit);
  }
  return out.str();
}

std::string FormatCrossingsJson(const std::vector<Crossing>& crossings, const UnitSystem& units) {
  std::ostringstream out;
  out << "{\"crossings\": [";
  for (std::size_t i = 0; i < crossings.size(); ++i) {
    const Crossing& c = crossings[i];
    out << (i == 0 ? "\n" : ",\n") << "  {\"kind\": " << JsonString(KindName(c.kind))
        << ", \"method\": " << JsonString(c.method)
        << ", \"fit\": " << JsonStringOrNull(c.fit_kind)
        << ", \"fit_name\": " << JsonStringOrNull(c.fit)
        << ", \"speed\": " << JsonNumber(c.speed)
        << ", \"speed_unit\": " << JsonString(units.velocity())
        << ", \"frequency_hz\": " << JsonNumber(FrequencyHz(c))
        << ", \"frequency_rad_s\": " << JsonNumber(c.frequency_rad_s)
        << ", \"reduced_frequency\": " << JsonNumber(c.reduced_frequency)
        << ", \"mode\": " << JsonString(c.mode)
        << ", \"direction\": " << JsonString(DirectionName(c))
        << ", \"eigenvalue_real\": " << JsonNumber(c.eigenvalue.real())
        << ", \"eigenvalue_imag\": " << JsonNumber(c.eigenvalue.imag()) << "}";
  }
  out << (crossings.empty() ? "" : "\n") << "],\n \"units\": {\"speed\": "
      << JsonString(units.velocity()) << ", \"frequency_hz\": "
      << JsonString(FrequencyHzUnit(units)) << ", \"frequency_rad_s\": "
      << JsonString(units.rate()) << ", \"eigenvalue\": " << JsonString(EigenvalueUnit(units))
      << "}}\n";
  return out.str();
}

}  // namespace adam
