#include "models/beam_wing.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/errors.h"

namespace adam {
namespace {

constexpr int kCoordinatesPerNode = 2;   // h/b, theta

void Require(bool ok, const char* field, const std::string& condition, double found) {
  if (ok) return;
  std::ostringstream msg;
  msg << "beam wing: " << field << " must be " << condition << "; found " << found;
  throw std::invalid_argument(msg.str());
}

void CheckParameters(const BeamWingParameters& p) {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  Require(p.num_strips >= 1, "num_strips", ">= 1", p.num_strips);
  Require(positive(p.span_m), "span_m", "> 0", p.span_m);
  Require(positive(p.semichord_m), "semichord_m", "> 0", p.semichord_m);
  Require(positive(p.mass_per_length_kg_m), "mass_per_length_kg_m", "> 0",
          p.mass_per_length_kg_m);
  Require(std::isfinite(p.x_alpha), "x_alpha", "finite", p.x_alpha);
  Require(positive(p.pitch_inertia_cg_kg_m), "pitch_inertia_cg_kg_m", "> 0",
          p.pitch_inertia_cg_kg_m);
  Require(p.elastic_axis > -1.0 && p.elastic_axis < 1.0, "elastic_axis", "in (-1, 1)",
          p.elastic_axis);
  Require(positive(p.bending_stiffness_n_m2), "bending_stiffness_n_m2", "> 0",
          p.bending_stiffness_n_m2);
  Require(positive(p.torsional_stiffness_n_m2), "torsional_stiffness_n_m2", "> 0",
          p.torsional_stiffness_n_m2);
  Require(p.stiffness_damping_s >= 0.0 && std::isfinite(p.stiffness_damping_s),
          "stiffness_damping_s", ">= 0", p.stiffness_damping_s);
  Require(p.flap_hinge > -1.0 && p.flap_hinge < 1.0, "flap_hinge", "in (-1, 1)", p.flap_hinge);
  for (const BeamWingFlap& flap : p.flaps) {
    Require(flap.from_fraction >= 0.0, "flap from_fraction", ">= 0", flap.from_fraction);
    Require(flap.to_fraction > flap.from_fraction && flap.to_fraction <= 1.0,
            "flap to_fraction", "> from_fraction and <= 1", flap.to_fraction);
  }
}

void CheckReducedFrequencies(const std::vector<double>& k) {
  RequireArgument(!k.empty(), "beam wing: needs at least one reduced frequency");
  for (std::size_t i = 0; i < k.size(); ++i) {
    const bool increasing = i == 0 || k[i] > k[i - 1];
    RequireArgument(k[i] >= 0.0 && std::isfinite(k[i]) && increasing,
                    "beam wing: reduced frequencies must be finite, >= 0 and strictly "
                    "increasing; k[" + ToText(i) + "] = " + ToText(k[i]));
  }
}

double NodeSpacing(const BeamWingParameters& p) { return p.span_m / p.num_strips; }

// Strip widths w_i of nodes 1..N (the trapezoidal rule: half a strip at the free tip).
Eigen::VectorXd StripWidths(const BeamWingParameters& p) {
  Eigen::VectorXd widths = Eigen::VectorXd::Constant(p.num_strips, NodeSpacing(p));
  widths(p.num_strips - 1) *= 0.5;
  return widths;
}

// The length of [from, to] x L inside each node's strip [y_i - dy/2, y_i + dy/2] cut to [0, L].
Eigen::VectorXd FlapLengths(const BeamWingParameters& p, const BeamWingFlap& flap) {
  const double dy = NodeSpacing(p);
  const double from = flap.from_fraction * p.span_m, to = flap.to_fraction * p.span_m;
  Eigen::VectorXd lengths(p.num_strips);
  for (int i = 0; i < p.num_strips; ++i) {
    const double y = (i + 1) * dy;
    const double lower = std::max(from, y - 0.5 * dy);
    const double upper = std::min({to, y + 0.5 * dy, p.span_m});
    lengths(i) = std::max(0.0, upper - lower);
  }
  return lengths;
}

// D2: nodal curvatures kappa_0..kappa_{N-1} from h_1..h_N, with h_0 = 0 and the ghost
// h_{-1} = h_1 of the clamped root (kappa_0 = 2 h_1 / dy^2).
Eigen::MatrixXd CurvatureOperator(int n, double dy) {
  Eigen::MatrixXd d2 = Eigen::MatrixXd::Zero(n, n);
  const double scale = 1.0 / (dy * dy);
  d2(0, 0) = 2.0 * scale;
  for (int r = 1; r < n; ++r) {   // kappa_r: nodes r-1, r, r+1 are columns r-2, r-1, r
    if (r >= 2) d2(r, r - 2) = scale;
    d2(r, r - 1) = -2.0 * scale;
    d2(r, r) = scale;
  }
  return d2;
}

// D1: element twist rates (theta_e - theta_{e-1}) / dy, e = 1..N, with theta_0 = 0.
Eigen::MatrixXd TwistRateOperator(int n, double dy) {
  Eigen::MatrixXd d1 = Eigen::MatrixXd::Zero(n, n);
  for (int e = 0; e < n; ++e) {
    d1(e, e) = 1.0 / dy;
    if (e >= 1) d1(e, e - 1) = -1.0 / dy;
  }
  return d1;
}

// Places the nodal matrices of h/b and of theta at the interleaved coordinates.
Eigen::MatrixXd Interleave(const Eigen::MatrixXd& plunge, const Eigen::MatrixXd& pitch) {
  const Eigen::Index n = plunge.rows();
  Eigen::MatrixXd result = Eigen::MatrixXd::Zero(kCoordinatesPerNode * n, kCoordinatesPerNode * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      result(2 * i, 2 * j) = plunge(i, j);
      result(2 * i + 1, 2 * j + 1) = pitch(i, j);
    }
  }
  return result;
}

// blockdiag(w_i block): the per-unit-span 2x2 section matrix integrated over each strip.
template <typename Matrix>
Matrix StripBlocks(const Eigen::VectorXd& widths, const Matrix& block) {
  const Eigen::Index n = widths.size();
  Matrix result = Matrix::Zero(kCoordinatesPerNode * n, kCoordinatesPerNode * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    result.block(2 * i, 2 * i, 2, 2) = widths(i) * block;
  }
  return result;
}

Eigen::MatrixXd SectionMass(const BeamWingParameters& p) {
  const double b = p.semichord_m, m = p.mass_per_length_kg_m;
  const double unbalance = m * p.x_alpha * b;   // S
  const double inertia_ea = p.pitch_inertia_cg_kg_m + m * std::pow(p.x_alpha * b, 2);
  Eigen::Matrix2d mass;
  mass << m * b * b, unbalance * b, unbalance * b, inertia_ea;
  return mass;
}

Eigen::MatrixXd Stiffness(const BeamWingParameters& p) {
  const int n = p.num_strips;
  const double dy = NodeSpacing(p), b = p.semichord_m;
  const Eigen::MatrixXd d2 = CurvatureOperator(n, dy);
  Eigen::VectorXd curvature_weights = Eigen::VectorXd::Ones(n);
  curvature_weights(0) = 0.5;   // trapezoidal end weight at the root (kappa_N = 0 at the tip)
  const Eigen::MatrixXd bending = p.bending_stiffness_n_m2 * b * b * dy * d2.transpose() *
                                  curvature_weights.asDiagonal() * d2;
  const Eigen::MatrixXd d1 = TwistRateOperator(n, dy);
  const Eigen::MatrixXd torsion = p.torsional_stiffness_n_m2 * dy * d1.transpose() * d1;
  return Interleave(bending, torsion);
}

// The 2-DOF section's Qhat(ik) at each k, with a trailing-edge flap column when the wing has
// flaps and then a gust column: only the elastic axis, the semichord, the hinge and C(k) enter
// the aerodynamics, so the section's inertia and frequencies are left at their defaults.
std::vector<Eigen::MatrixXcd> SectionAerodynamics(const BeamWingParameters& p,
                                                  const std::vector<double>& k) {
  TypicalSectionParameters section;
  section.with_flap = false;
  section.semichord = p.semichord_m;
  section.a = p.elastic_axis;
  section.circulation = p.circulation;
  section.te_flap = !p.flaps.empty();
  section.te_hinge = p.flap_hinge;
  section.gust = p.gust;
  return MakeTypicalSection(section, k).tables.at(0).matrices;
}

// Q(ik) of the wing from the section's: the strip blocks, then one column per flap (the
// section's flap column times the flap's length in each strip), then the gust column (the
// section's times each strip's width).
Eigen::MatrixXcd WingAerodynamics(const BeamWingParameters& p, const Eigen::VectorXd& widths,
                                  const std::vector<Eigen::VectorXd>& flap_lengths,
                                  const Eigen::MatrixXcd& section) {
  const int n = kCoordinatesPerNode * p.num_strips;
  const int flaps = static_cast<int>(flap_lengths.size());
  Eigen::MatrixXcd q = Eigen::MatrixXcd::Zero(n, n + flaps + (p.gust ? 1 : 0));
  q.leftCols(n) = StripBlocks<Eigen::MatrixXcd>(widths, section.leftCols(kCoordinatesPerNode));
  auto spread = [&](const Eigen::VectorXd& lengths, const Eigen::VectorXcd& column) {
    Eigen::VectorXcd result(n);
    for (int i = 0; i < p.num_strips; ++i) {
      result.segment(kCoordinatesPerNode * i, kCoordinatesPerNode) = lengths(i) * column;
    }
    return result;
  };
  for (int f = 0; f < flaps; ++f) {
    q.col(n + f) = spread(flap_lengths[f], section.col(kCoordinatesPerNode));
  }
  if (p.gust) q.col(n + flaps) = spread(widths, section.col(section.cols() - 1));
  return q;
}

void AddFlaps(const BeamWingParameters& p, ModalStructure* structure) {
  for (std::size_t f = 0; f < p.flaps.size(); ++f) {
    structure->control_surfaces.push_back("flap_" + std::to_string(f + 1));
  }
  const int n = structure->num_structural(), n_c = structure->num_controls();
  structure->mass_sc = Eigen::MatrixXd::Zero(n, n_c);
  structure->damping_sc = Eigen::MatrixXd::Zero(n, n_c);
  structure->stiffness_sc = Eigen::MatrixXd::Zero(n, n_c);
}

std::vector<std::string> CoordinateNames(int n) {
  std::vector<std::string> names;
  for (int i = 1; i <= n; ++i) {
    names.push_back("h/b_" + std::to_string(i));
    names.push_back("theta_" + std::to_string(i));
  }
  return names;
}

std::string DescribeWing(const BeamWingParameters& p) {
  std::ostringstream name;
  name << "beam wing, " << p.num_strips << " strips ("
       << (p.circulation == CirculationModel::kExact ? "exact" : "Jones")
       << " C(k)): L=" << p.span_m << " b=" << p.semichord_m << " m=" << p.mass_per_length_kg_m
       << " I_cg=" << p.pitch_inertia_cg_kg_m << " a=" << p.elastic_axis
       << " x_alpha=" << p.x_alpha << " EI=" << p.bending_stiffness_n_m2
       << " GJ=" << p.torsional_stiffness_n_m2;
  if (p.stiffness_damping_s > 0.0) name << " C=" << p.stiffness_damping_s << " K";
  for (const BeamWingFlap& flap : p.flaps) {
    name << " flap " << flap.from_fraction << "-" << flap.to_fraction << " L";
  }
  if (!p.flaps.empty()) name << " hinge c=" << p.flap_hinge;
  if (p.gust) name << " gust=wg";
  return name.str();
}

}  // namespace

AeroelasticPlant MakeBeamWing(const BeamWingParameters& parameters,
                              const std::vector<double>& reduced_frequencies) {
  CheckParameters(parameters);
  CheckReducedFrequencies(reduced_frequencies);
  const BeamWingParameters& p = parameters;
  const Eigen::VectorXd widths = StripWidths(p);

  AeroelasticPlant plant;
  plant.name = DescribeWing(p);
  ModalStructure& structure = plant.structure;
  structure.coordinates = CoordinateNames(p.num_strips);
  for (int i = 0; i < p.num_strips; ++i) {
    structure.coordinate_units.push_back("1");
    structure.coordinate_units.push_back("rad");
  }
  structure.mass = StripBlocks(widths, SectionMass(p));
  structure.stiffness = Stiffness(p);
  structure.damping = p.stiffness_damping_s * structure.stiffness;
  AddFlaps(p, &structure);
  if (p.gust) structure.gust_inputs.push_back("wg");
  plant.reference.semichord = p.semichord_m;
  plant.reference.reference_area = p.semichord_m * p.semichord_m;

  AeroTable table;
  table.mach = 0.0;
  table.reduced_frequencies = reduced_frequencies;
  table.num_gust_columns = structure.num_gusts();
  std::vector<Eigen::VectorXd> flap_lengths;
  for (const BeamWingFlap& flap : p.flaps) flap_lengths.push_back(FlapLengths(p, flap));
  for (const Eigen::MatrixXcd& section : SectionAerodynamics(p, reduced_frequencies)) {
    table.matrices.push_back(WingAerodynamics(p, widths, flap_lengths, section));
  }
  plant.tables.push_back(std::move(table));
  return plant;
}

}  // namespace adam
