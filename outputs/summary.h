#pragma once
// Human- and machine-readable summaries of a run: the flutter/divergence table with the
// root-locus and p-k results side by side, the fit-quality summary, and the crossing table as
// JSON (docs/hdf5-layout.md, "JSON crossing table").
#include <string>
#include <vector>

#include "models/aeroelastic_plant.h"
#include "models/flutter_analysis.h"
#include "models/rational_fit.h"

namespace adam {

// A root-locus crossing and the p-k crossing of the same kind nearest to it in speed.
struct CrossingComparison {
  const Crossing* root_locus = nullptr;
  const Crossing* pk = nullptr;               // null when p-k found no crossing of that kind
  double speed_difference_percent = 0.0;      // 100 (V_root_locus - V_pk) / V_pk
};

// One comparison per root-locus crossing, in the order given. Pointers refer into `crossings`.
std::vector<CrossingComparison> CompareMethods(const std::vector<Crossing>& crossings);

// Text table: one line per root-locus crossing with its p-k partner, then the p-k crossings that
// no root-locus crossing was matched with.
std::string FormatCrossingTable(const std::vector<Crossing>& crossings, const UnitSystem& units);

struct NamedFit {
  std::string name;   // the deck's fit name (a sub-range Pade fit: one entry per range)
  AeroFit fit;
};

// One line per fit: kind, k range, worst errors (FitErrors) and the element where they occur.
std::string FormatFitSummary(const std::vector<NamedFit>& fits);

// {"crossings": [{"kind", "method", "fit" (fit kind or null), "fit_name", "speed",
//  "speed_unit", "frequency_hz", "frequency_rad_s", "reduced_frequency", "mode", "direction",
//  "eigenvalue_real", "eigenvalue_imag"}, ...], "units": {...}}; numbers with 17 significant
// digits, non-finite numbers as null.
std::string FormatCrossingsJson(const std::vector<Crossing>& crossings, const UnitSystem& units);

}  // namespace adam
