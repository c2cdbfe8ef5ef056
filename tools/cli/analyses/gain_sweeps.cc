// Closed-loop flutter speed over a multiplier on one block's gain (analyses.closed_loop.
// gain_sweeps), on the first fit, with p-k beside it when the deck asks.
#include "outputs/summary.h"
#include "tools/cli/analyses/closed_loop_wanted.h"
#include "tools/cli/analysis.h"

namespace adam::cli {
namespace {

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kGainSweeps; }
  bool Wanted(const Deck& deck, const JobRequest& request) const override {
    return ClosedLoopAnalysesWanted(deck, request) && deck.flutter &&
           !deck.closed_loop->gain_sweeps.empty();
  }
  std::vector<AnalysisKind> needs() const override { return {AnalysisKind::kFits}; }

  void Run(JobContext& job) const override {
    const Deck& deck = job.deck;
    const JobFit& fit = job.state.fits.front();
    for (const GainSweepSpec& spec : deck.closed_loop->gain_sweeps) {
      job.state.gain_sweeps.push_back(SweepFlutterOverGain(
          deck.plant, fit.named.fit, fit.named.name, *job.state.builder,
          ToOptions(*deck.flutter), spec.block, spec.multipliers,
          deck.flutter->pk ? fit.table : nullptr));
    }
  }

  void Write(JobContext& job) const override {
    for (const GainSweep& sweep : job.state.gain_sweeps) job.file.WriteGainSweep(sweep.block, sweep);
  }

  void Report(JobContext& job) const override {
    if (!job.request.flutter) return;
    for (const GainSweep& sweep : job.state.gain_sweeps) {
      job.details << FormatGainSweepTable(sweep, job.deck.plant.units) << "\n";
    }
  }
};

}  // namespace

const Analysis& GainSweepsAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
