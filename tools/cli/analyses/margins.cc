// Loop-at-a-time and multiloop margins over speed against the requirement
// (analyses.closed_loop.margins).
#include <sstream>

#include "outputs/summary.h"
#include "tools/cli/analyses/closed_loop_wanted.h"
#include "tools/cli/analysis.h"

namespace adam::cli {
namespace {

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kMargins; }
  bool Wanted(const Deck& deck, const JobRequest& request) const override {
    return ClosedLoopAnalysesWanted(deck, request) && deck.closed_loop->margins.has_value();
  }
  std::vector<AnalysisKind> needs() const override { return {AnalysisKind::kFits}; }

  void Run(JobContext& job) const override {
    const Deck& deck = job.deck;
    const MarginSpec& spec = *deck.closed_loop->margins;
    const double density = deck.flutter ? deck.flutter->density : 0.0;
    job.state.margins = SurveyMargins(
        deck.plant, FitOrFirst(job.state.fits, spec.fit).named.fit, *job.state.builder, density,
        spec.velocities, spec.open_at, Frequencies(spec.frequencies),
        {spec.gain_margin_db, spec.phase_margin_deg});
  }

  void Write(JobContext& job) const override { job.file.WriteMarginSurvey(*job.state.margins); }

  void Report(JobContext& job) const override {
    if (!job.request.flutter) return;
    job.details << FormatMarginTable(*job.state.margins, job.deck.plant.units) << "\n";
    job.out << Verdict(*job.state.margins) << "\n";
  }

 private:
  // "margins: 5 speeds x 1 loop, every one meets +-6 dB, +-45 deg" or which do not.
  static std::string Verdict(const MarginSurvey& survey) {
    std::size_t cuts = 0, failing = 0;
    for (const MarginPoint& point : survey.points) {
      for (bool meets : point.meets_requirement) {
        ++cuts;
        if (!meets) ++failing;
      }
    }
    std::ostringstream text;
    text << "margins: " << survey.points.size() << " speeds x " << survey.loops.size()
         << " loop(s): " << (failing == 0 ? "every one meets" : std::to_string(failing) + " of " +
                                                                    std::to_string(cuts) +
                                                                    " miss")
         << " +-" << survey.requirement.gain_margin_db << " dB, +-"
         << survey.requirement.phase_margin_deg << " deg";
    return text.str();
  }
};

}  // namespace

const Analysis& MarginsAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
