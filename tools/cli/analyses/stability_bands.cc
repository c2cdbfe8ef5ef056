// The stable speed bands of every closed-loop sweep: the closed-loop flutter sweep of each fit
// and method, and each gain sweep at each multiplier.
#include "models/velocity_root_locus.h"
#include "outputs/summary.h"
#include "tools/cli/analysis.h"

namespace adam::cli {
namespace {

// Unstable roots at the first speed of the closed-loop flutter sweep of `fit` by `method` (the
// eigenvalue methods count them; p-k does not know).
int UnstableAtStart(const ClosedLoopFlutter& closed, const std::string& fit,
                    CrossingMethod method) {
  for (const VelocityRootLocus& locus : closed.loci) {
    if (locus.fit == fit && method == CrossingMethod::kRootLocus) {
      return CountUnstableBranches(locus, 0);
    }
  }
  for (const auto& [name, locus] : closed.sampled) {
    if (name == fit && method == CrossingMethod::kZPlane) return CountUnstableBranches(locus, 0);
  }
  return -1;
}

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kStabilityBands; }
  bool Wanted(const Deck& deck, const JobRequest& request) const override {
    const bool flutter = !deck.closed_loop || deck.closed_loop->flutter;
    const bool sweeps = deck.closed_loop && !deck.closed_loop->gain_sweeps.empty() &&
                        request.verify_margin == 0.0;
    return deck.fcs && deck.flutter && (flutter || sweeps) &&
           (request.flutter || request.simulations);
  }
  // Either sweep may be absent; a failed one leaves its crossings empty.
  std::vector<AnalysisKind> needs() const override { return {AnalysisKind::kFits}; }

  void Run(JobContext& job) const override {
    JobState& state = job.state;
    const ClosedLoopFlutter& closed = state.closed;
    state.stability_bands = BandTables(
        ToString(AnalysisKind::kClosedLoopFlutter), 1.0, closed.crossings,
        [&closed](const std::string& fit, CrossingMethod method) {
          return UnstableAtStart(closed, fit, method);
        });
    for (const GainSweep& sweep : state.gain_sweeps) {
      for (std::size_t i = 0; i < sweep.multipliers.size(); ++i) {
        const int unstable = i < sweep.unstable_at_first_speed.size()
                                 ? sweep.unstable_at_first_speed[i]
                                 : -1;
        const std::vector<StabilityBandTable> tables = BandTables(
            "gain_sweep " + sweep.block, sweep.multipliers[i], sweep.crossings[i],
            [unstable](const std::string&, CrossingMethod method) {
              return method == CrossingMethod::kPk ? -1 : unstable;
            });
        state.stability_bands.insert(state.stability_bands.end(), tables.begin(), tables.end());
      }
    }
  }

  void Write(JobContext& job) const override {
    job.file.WriteStabilityBands(job.state.stability_bands);
  }

  void Report(JobContext& job) const override {
    if (!job.request.flutter) return;
    job.details << FormatStabilityBands(job.state.stability_bands, job.deck.plant.units) << "\n";
  }
};

}  // namespace

const Analysis& StabilityBandsAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
