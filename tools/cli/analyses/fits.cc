// The deck's rational fits, each on its own: a fit that fails (an unstable Pade denominator, a
// singular least-squares system) is a finding, and the analyses go on with the others.
#include "engine/errors.h"
#include "outputs/summary.h"
#include "tools/cli/analysis.h"

namespace adam::cli {
namespace {

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kFits; }
  bool Wanted(const Deck& deck, const JobRequest&) const override { return !deck.fits.empty(); }

  void Run(JobContext& job) const override {
    for (const FitSpec& spec : job.deck.fits) {
      try {
        for (JobFit& fit : MakeFit(job.deck, spec)) job.state.fits.push_back(std::move(fit));
      } catch (const NumericalError& e) {
        job.Fail("fits/" + spec.name, e.what());
      }
    }
    if (job.state.fits.empty()) throw NumericalError("every fit of the deck failed");
  }

  void Write(JobContext& job) const override { WriteFits(job.state.fits, job.file); }

  void Report(JobContext& job) const override {
    std::vector<NamedFit> named;
    for (const JobFit& f : job.state.fits) named.push_back(f.named);
    // The fits are the result of `adam fit`; of the other commands, a detail.
    const bool fits_only = !job.request.flutter && !job.request.simulations;
    (fits_only ? job.out : job.details) << FormatFitSummary(named) << "\n";
  }
};

}  // namespace

const Analysis& FitsAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
