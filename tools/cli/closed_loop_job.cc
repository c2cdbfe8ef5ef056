#include "tools/cli/closed_loop_job.h"

#include <algorithm>
#include <iomanip>

#include "engine/frequency_response.h"
#include "engine/hybrid_simulation.h"
#include "models/aeroelastic_state_space.h"
#include "models/closed_loop_analysis.h"
#include "models/velocity_root_locus.h"
#include "outputs/summary.h"

namespace adam::cli {
namespace {

std::vector<double> Frequencies(const FrequencyGrid& grid) {
  if (!grid.values.empty()) return grid.values;
  return LogSpacedFrequencies(grid.min_rad_s, grid.max_rad_s, grid.count);
}

// The fit a closed-loop analysis names, or the deck's first.
const JobFit& FitOrFirst(const std::vector<JobFit>& fits, const std::string& name) {
  return name.empty() ? fits.front() : FindFit(fits, name);
}

// Crossings alone would hide a root that is unstable from the first speed on.
void ReportUnstableAtFirstSpeed(const VelocityRootLocus& locus, const UnitSystem& units,
                                std::ostream& out) {
  if (CountUnstableBranches(locus, 0) == 0) return;
  out << "note: with the FCS closed, fit " << locus.fit << " is already unstable at V = "
      << locus.velocities.front() << " " << units.velocity() << ":";
  for (Eigen::Index b = 0; b < locus.eigenvalues.rows(); ++b) {
    const std::complex<double> s = locus.eigenvalues(b, 0);
    if (s.real() > 0.0) out << " " << locus.branch_names[b] << " (s = " << s.real() << " + " << s.imag() << "i)";
  }
  out << "\n";
}

std::vector<Crossing> RunClosedLoopFlutter(const Deck& deck, const std::vector<JobFit>& fits,
                                           const ClosedLoopBuilder& builder, bool report,
                                           ResultFile& file, std::ostream& out) {
  const FlutterRun run = RunFlutter(deck, fits, MakeClosure(builder), out);
  for (const VelocityRootLocus& locus : run.loci) {
    file.WriteClosedLoopRootLocus(locus);
    if (report) ReportUnstableAtFirstSpeed(locus, deck.plant.units, out);
  }
  if (run.pk) file.WriteClosedLoopPk(*run.pk);
  file.WriteClosedLoopCrossings(run.crossings);
  if (report) {
    out << "closed loop (flight control system closed):\n"
        << FormatCrossingTable(run.crossings, deck.plant.units) << "\n";
  }
  return run.crossings;
}

// A loop with digital segments: the z-plane root locus of each fit over the frame.
std::vector<Crossing> RunSampledFlutter(const Deck& deck, const std::vector<JobFit>& fits,
                                        const ClosedLoopBuilder& builder, bool report,
                                        ResultFile& file, std::ostream& out) {
  std::vector<Crossing> crossings;
  const UnitSystem& units = deck.plant.units;
  const FlutterOptions options = ToOptions(*deck.flutter);
  double frame_s = 0.0;
  for (const JobFit& fit : fits) {
    const SampledRootLocus locus =
        ComputeSampledRootLocus(deck.plant, fit.named.fit, builder, options);
    frame_s = locus.period_s;
    file.WriteSampledRootLocus(fit.named.name, locus);
    const std::vector<Crossing> found = ToCrossings(locus, fit.named.name, FitKindName(fit.named.fit),
                                                    deck.plant.reference.semichord);
    crossings.insert(crossings.end(), found.begin(), found.end());
    if (!report) continue;
    if (const int unstable = CountUnstableBranches(locus, 0)) {
      out << "note: with the digital FCS closed, fit " << fit.named.name << " has " << unstable
          << " z-root(s) outside the unit circle already at V = " << locus.velocities.front()
          << " " << units.velocity() << "\n";
    }
    for (const SampledCrossing& c : locus.crossings) {
      if (!c.aliased) continue;
      out << "warning: the " << c.mode << " crossing at V = " << c.speed << " " << units.velocity()
          << " (fit " << fit.named.name << ") is at " << c.s.imag() << " " << units.rate()
          << ", above the Nyquist frequency " << M_PI / locus.period_s << " " << units.rate()
          << ": the sampled loop sees it aliased to " << c.s_principal.imag() << "\n";
    }
  }
  file.WriteClosedLoopCrossings(crossings);
  if (report) {
    out << "closed loop (sampled data: z-plane root locus over the frame T = " << frame_s << " "
        << units.time << ", s = ln(z) / T):\n"
        << FormatCrossingTable(crossings, units) << "\n";
    if (deck.flutter->pk) {
      out << "note: p-k is not run on a sampled-data loop; the z-plane root locus is its "
             "flutter analysis\n";
    }
  }
  return crossings;
}

void RunGainSweeps(const Deck& deck, const std::vector<JobFit>& fits,
                   const ClosedLoopBuilder& builder, bool report, ResultFile& file,
                   std::ostream& out) {
  const int mach = deck.fits.front().mach_index;
  for (const GainSweepSpec& spec : deck.closed_loop->gain_sweeps) {
    const JobFit& fit = fits.front();
    const GainSweep sweep = SweepFlutterOverGain(
        deck.plant, fit.named.fit, fit.named.name, builder, ToOptions(*deck.flutter), spec.block,
        spec.multipliers, deck.flutter->pk ? &deck.plant.tables.at(mach) : nullptr);
    file.WriteGainSweep(spec.block, sweep);
    if (report) out << FormatGainSweepTable(sweep, deck.plant.units) << "\n";
  }
}

void RunGainRootLoci(const Deck& deck, const std::vector<JobFit>& fits,
                     const ClosedLoopBuilder& builder, bool report, ResultFile& file,
                     std::ostream& out) {
  for (const GainRootLocusSpec& spec : deck.closed_loop->gain_root_loci) {
    const double density = deck.flutter ? deck.flutter->density : 0.0;
    const GainRootLocus locus =
        ComputeGainRootLocus(deck.plant, FitOrFirst(fits, spec.fit).named.fit, builder,
                             {density, spec.velocity}, spec.block, spec.multipliers);
    file.WriteGainRootLocus(spec.name, locus);
    if (!report) continue;
    out << "gain root locus " << spec.name << " (" << spec.block << " at V = " << spec.velocity
        << " " << deck.plant.units.velocity() << "):";
    if (locus.locus.crossings.empty()) out << " no crossing of the stability boundary";
    for (const RootCrossing& c : locus.locus.crossings) {
      out << std::setprecision(6) << " multiplier " << c.parameter << " ("
          << (c.destabilizing ? "destabilizing" : "stabilizing") << ", "
          << (locus.frame_s > 0.0 ? "z" : "s") << " = " << c.eigenvalue.real()
          << (c.eigenvalue.imag() < 0 ? " - " : " + ") << std::abs(c.eigenvalue.imag()) << "i)";
    }
    out << "\n";
  }
}

MarginSurvey RunMargins(const Deck& deck, const std::vector<JobFit>& fits,
                const ClosedLoopBuilder& builder, bool report, ResultFile& file,
                std::ostream& out) {
  const MarginSpec& spec = *deck.closed_loop->margins;
  const double density = deck.flutter ? deck.flutter->density : 0.0;
  const MarginSurvey survey = SurveyMargins(
      deck.plant, FitOrFirst(fits, spec.fit).named.fit, builder, density, spec.velocities,
      spec.open_at, Frequencies(spec.frequencies), {spec.gain_margin_db, spec.phase_margin_deg});
  file.WriteMarginSurvey(survey);
  if (report) out << FormatMarginTable(survey, deck.plant.units) << "\n";
  return survey;
}

void RunFrequencyResponses(const Deck& deck, const std::vector<JobFit>& fits,
                           const ClosedLoopBuilder& builder, ResultFile& file) {
  for (const FrequencyResponseSpec& spec : deck.closed_loop->frequency_responses) {
    const double density = deck.flutter ? deck.flutter->density : 0.0;
    const FlightCondition condition{density, spec.velocity};
    StateSpace system;
    double sample_time_s = 0.0;
    FrequencyResponseInfo info;
    info.velocity = spec.velocity;
    info.density = density;
    info.open_at = spec.open_at;
    if (!spec.segment.empty()) {
      const auto& segments = builder.fcs().segments;
      const auto it = std::find_if(segments.begin(), segments.end(),
                                   [&spec](const Segment& s) { return s.name == spec.segment; });
      system = builder.RealizeSegment(static_cast<int>(it - segments.begin()), condition);
      sample_time_s = it->sample_time_s;
      info.what = "segment " + spec.segment;
    } else if (builder.fcs().sampled_data()) {
      if (spec.open_at.empty()) {
        throw std::invalid_argument(
            "frequency response '" + spec.name +
            "': a loop with digital segments has a transfer function only between samples; "
            "open it at digital segment outputs (open_at)");
      }
      const JobFit& fit = FitOrFirst(fits, spec.fit);
      const SampledDataSystem loop =
          BuildSampledLoop(deck.plant, fit.named.fit, builder, condition, spec.open_at);
      system = loop.system;
      sample_time_s = loop.frame_s;
      info.fit = fit.named.name;
      info.what = "sampled loop";
      for (std::size_t i = 0; i < spec.open_at.size(); ++i) {
        info.what += (i == 0 ? " opened at " : ", ") + spec.open_at[i];
      }
    } else {
      const JobFit& fit = FitOrFirst(fits, spec.fit);
      ClosedLoopOptions options;
      options.open_at = spec.open_at;
      system = BuildClosedLoop(deck.plant, fit.named.fit, builder, condition, options);
      info.fit = fit.named.name;
      info.what = "closed loop";
      for (std::size_t i = 0; i < spec.open_at.size(); ++i) {
        info.what += (i == 0 ? " opened at " : ", ") + spec.open_at[i];
      }
    }
    const FrequencyResponse response =
        ComputeFrequencyResponse(SelectChannels(system, spec.inputs, spec.outputs),
                                 Frequencies(spec.frequencies), sample_time_s);
    file.WriteFrequencyResponse(spec.name, response, info);
  }
}

}  // namespace

ClosedLoopOutcome RunClosedLoop(const Deck& deck, const std::vector<JobFit>& fits,
                                const ClosedLoopBuilder& builder, bool report, bool flutter_only,
                                ResultFile& file, std::ostream& out) {
  const ClosedLoopSpec spec = deck.closed_loop.value_or(ClosedLoopSpec{});
  ClosedLoopOutcome outcome;
  if (fits.empty()) return outcome;
  if (spec.flutter && deck.flutter) {
    outcome.crossings = builder.fcs().sampled_data()
                            ? RunSampledFlutter(deck, fits, builder, report, file, out)
                            : RunClosedLoopFlutter(deck, fits, builder, report, file, out);
  }
  if (!deck.closed_loop || flutter_only) return outcome;
  if (deck.flutter) RunGainSweeps(deck, fits, builder, report, file, out);
  RunGainRootLoci(deck, fits, builder, report, file, out);
  if (spec.margins) outcome.margins = RunMargins(deck, fits, builder, report, file, out);
  RunFrequencyResponses(deck, fits, builder, file);
  return outcome;
}

}  // namespace adam::cli
