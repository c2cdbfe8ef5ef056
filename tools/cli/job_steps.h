#pragma once
// Steps of a job (tools/cli/job.h) shared by the open-loop and the closed-loop analyses.
#include <ostream>
#include <string>
#include <vector>

#include "inputs/deck.h"
#include "models/flutter_analysis.h"
#include "models/pk_method.h"
#include "outputs/result_file.h"
#include "outputs/summary.h"

namespace adam::cli {

// A fit as the job uses it: the deck's spec, the table it was made on, and (for Pade fits on k
// sub-ranges) which range.
struct JobFit {
  NamedFit named;
  const FitSpec* spec = nullptr;
  const AeroTable* table = nullptr;
};

// Every fit of the deck, each written to the file as it is made.
std::vector<JobFit> MakeFits(const Deck& deck, ResultFile& file);

FlutterOptions ToOptions(const FlutterSpec& spec);

// The fit named `name`, or the first k sub-range of the Pade fit of that name.
const JobFit& FindFit(const std::vector<JobFit>& fits, const std::string& name);

// The lowest destabilizing root-locus (or z-plane) flutter crossing of the fit named `fit` (or
// of its k sub-ranges); null when there is none.
const Crossing* LowestFlutter(const std::vector<Crossing>& crossings, const std::string& fit);

// The velocity root locus of every fit and, when the deck asks, p-k on the first fit's table,
// of the plant alone (no closure) or closed by a flight control system.
struct FlutterRun {
  std::vector<VelocityRootLocus> loci;
  std::optional<PkResult> pk;
  std::vector<Crossing> crossings;   // of every locus (inside each fit's k range), then p-k
};
FlutterRun RunFlutter(const Deck& deck, const std::vector<JobFit>& fits,
                      const PlantClosure& closure, std::ostream& out);

}  // namespace adam::cli
