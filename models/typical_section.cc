#include "models/typical_section.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace adam {
namespace {

using Complex = std::complex<double>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kEulerGamma = 0.57721566490153286061;

// Below this k the leading terms of the small-argument expansion,
// C(k) = 1 - (pi/2) k + i k (ln(k/2) + gamma) + O(k^2 ln^2 k), are exact to round-off
// (k^2 ln^2 k < 5e-16), and the Neumann functions (Y1 ~ -2/(pi k)) are kept from overflowing.
constexpr double kSmallReducedFrequency = 1e-9;

Complex ExactTheodorsen(double k) {
  if (k == 0.0) return 1.0;
  if (k < kSmallReducedFrequency) {
    return Complex(1.0 - 0.5 * kPi * k, k * (std::log(0.5 * k) + kEulerGamma));
  }
  // Hankel functions of the second kind, H_n^(2) = J_n - i Y_n.
  const Complex h0(std::cyl_bessel_j(0.0, k), -std::cyl_neumann(0.0, k));
  const Complex h1(std::cyl_bessel_j(1.0, k), -std::cyl_neumann(1.0, k));
  return h1 / (h1 + Complex(0.0, 1.0) * h0);
}

Complex JonesTheodorsen(double k) {
  const Complex p(0.0, k);
  return 1.0 - 0.165 * p / (p + 0.0455) - 0.335 * p / (p + 0.3);
}

void CheckParameters(const TypicalSectionParameters& s) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("typical section: " + what);
  };
  auto describe = [](const char* name, double value) {
    std::ostringstream msg;
    msg << name << " = " << value;
    return msg.str();
  };
  require(s.semichord > 0.0, describe("semichord must be > 0; found", s.semichord));
  require(s.mass_ratio > 0.0, describe("mass_ratio must be > 0; found", s.mass_ratio));
  require(s.reference_density > 0.0,
          describe("reference_density must be > 0; found", s.reference_density));
  require(s.r_alpha_squared > 0.0,
          describe("r_alpha_squared must be > 0; found", s.r_alpha_squared));
  require(std::isfinite(s.a), describe("elastic axis a must be finite; found", s.a));
  require(s.omega_h >= 0.0 && s.omega_alpha >= 0.0,
          "uncoupled frequencies omega_h, omega_alpha must be >= 0");
  if (s.with_flap) {
    require(s.c > -1.0 && s.c < 1.0, describe("flap hinge c must lie in (-1, 1); found", s.c));
    require(s.r_beta_squared > 0.0,
            describe("r_beta_squared must be > 0 with a flap; found", s.r_beta_squared));
    require(s.omega_beta >= 0.0, describe("omega_beta must be >= 0; found", s.omega_beta));
  }
  require(!s.hinge_drive || s.with_flap, "a hinge drive needs the 3-DOF section's flap");
  // A prescribed surface's hinge-moment row would be needed on a 3-DOF section, and its
  // flap column describes a hinge other than the structural flap's.
  require(!(s.le_flap || s.te_flap) || !s.with_flap,
          "prescribed leading- and trailing-edge flaps are for the 2-DOF section");
  require(!s.le_flap || (s.le_hinge > -1.0 && s.le_hinge < 1.0),
          describe("leading-edge flap hinge must lie in (-1, 1); found", s.le_hinge));
  require(!s.te_flap || (s.te_hinge > -1.0 && s.te_hinge < 1.0),
          describe("trailing-edge flap hinge must lie in (-1, 1); found", s.te_hinge));
}

void CheckReducedFrequencies(const std::vector<double>& k) {
  if (k.empty()) {
    throw std::invalid_argument("typical section: needs at least one reduced frequency");
  }
  for (size_t i = 0; i < k.size(); ++i) {
    const bool increasing = i == 0 || k[i] > k[i - 1];
    if (!(k[i] >= 0.0) || !std::isfinite(k[i]) || !increasing) {
      std::ostringstream msg;
      msg << "typical section: reduced frequencies must be finite, >= 0 and strictly "
             "increasing; k["
          << i << "] = " << k[i];
      throw std::invalid_argument(msg.str());
    }
  }
}

Eigen::MatrixXd StructuralMass(const TypicalSectionParameters& s, double m) {
  const int n = s.with_flap ? 3 : 2;
  Eigen::MatrixXd mass(n, n);
  mass.topLeftCorner(2, 2) << 1.0, s.x_alpha, s.x_alpha, s.r_alpha_squared;
  if (s.with_flap) {
    const double coupling = s.r_beta_squared + s.x_beta * (s.c - s.a);
    mass(0, 2) = mass(2, 0) = s.x_beta;
    mass(1, 2) = mass(2, 1) = coupling;
    mass(2, 2) = s.r_beta_squared;
  }
  return m * s.semichord * s.semichord * mass;
}

Eigen::MatrixXd StructuralStiffness(const TypicalSectionParameters& s, double m) {
  Eigen::VectorXd diagonal(s.with_flap ? 3 : 2);
  diagonal(0) = s.omega_h * s.omega_h;
  diagonal(1) = s.r_alpha_squared * s.omega_alpha * s.omega_alpha;
  if (s.with_flap) diagonal(2) = s.r_beta_squared * s.omega_beta * s.omega_beta;
  return m * s.semichord * s.semichord * diagonal.asDiagonal().toDenseMatrix();
}

// Circulatory lift 2 pi rho U b C Q and its moments, per unit Q / U, in units of pi rho b U^2
// (lift) and pi rho b^2 U^2 (moments): the flat-plate loading's lift, moment about the EA and
// flap hinge moment.
Eigen::VectorXd CirculationLever(const TypicalSectionParameters& s, const TFunctions& t) {
  Eigen::VectorXd lever(s.with_flap ? 3 : 2);
  lever(0) = 2.0;
  lever(1) = 2.0 * (s.a + 0.5);
  if (s.with_flap) lever(2) = -t.T12 / kPi;
  return lever;
}

// Qhat(p) at p = ik: Theodorsen's lift and moments (BENCHMARKS.md) with h = b (h/b),
// d/dt = (U/b) p, divided by q_dyn b^2 = rho U^2 b^2 / 2. Every bracket [...] of the closed
// forms carries the factor pi rho b^2 U^2 = 2 pi q_dyn b^2 after this substitution; the
// generalized force of h/b is -b L (virtual work of the downward force -L on dh = b d(h/b)).
Eigen::MatrixXcd AerodynamicMatrix(const TypicalSectionParameters& s, const TFunctions& t,
                                   double k) {
  const Complex p(0.0, k);
  const Complex p2 = p * p;
  const Complex C = TheodorsenFunction(k, s.circulation);
  const double a = s.a;
  const int n = s.with_flap ? 3 : 2;

  // Circulatory downwash Q / U at the three-quarter chord, per coordinate.
  Eigen::RowVectorXcd downwash(n);
  downwash(0) = p;
  downwash(1) = 1.0 + (0.5 - a) * p;
  if (s.with_flap) downwash(2) = t.T10 / kPi + t.T11 * p / (2.0 * kPi);

  // Noncirculatory brackets, per coordinate, in units of pi rho b U^2 (lift), pi rho b^2 U^2
  // (moments).
  Eigen::MatrixXcd noncirculatory = Eigen::MatrixXcd::Zero(n, n);
  noncirculatory(0, 0) = p2;
  noncirculatory(0, 1) = p - a * p2;
  noncirculatory(1, 0) = a * p2;
  noncirculatory(1, 1) = -(0.5 - a) * p - (0.125 + a * a) * p2;
  if (s.with_flap) {
    const double c = s.c;
    const double pi2 = kPi * kPi;
    noncirculatory(0, 2) = -(t.T4 * p + t.T1 * p2) / kPi;
    noncirculatory(1, 2) = (-(t.T4 + t.T10) + (-t.T1 + t.T8 + (c - a) * t.T4 - 0.5 * t.T11) * p +
                            (t.T7 + (c - a) * t.T1) * p2) /
                           kPi;
    noncirculatory(2, 0) = t.T1 * p2 / kPi;
    noncirculatory(2, 1) = ((2.0 * t.T9 + t.T1 - (a - 0.5) * t.T4) * p - 2.0 * t.T13 * p2) / kPi;
    noncirculatory(2, 2) = (-(t.T5 - t.T4 * t.T10) + 0.5 * t.T4 * t.T11 * p + t.T3 * p2) / pi2;
  }

  Eigen::MatrixXcd bracket = noncirculatory + C * CirculationLever(s, t) * downwash;
  // Lift acts upward while the generalized force of h/b is positive down: -b L.
  bracket.row(0) *= -1.0;
  return 2.0 * kPi * bracket;
}

std::string DescribeSection(const TypicalSectionParameters& s) {
  std::ostringstream name;
  name << "typical-section " << (s.with_flap ? "3-DOF" : "2-DOF") << " ("
       << (s.circulation == CirculationModel::kExact ? "exact" : "Jones") << " C(k)): b="
       << s.semichord << " mu=" << s.mass_ratio << " rho_ref=" << s.reference_density
       << " a=" << s.a << " x_alpha=" << s.x_alpha << " r_alpha^2=" << s.r_alpha_squared
       << " omega_h=" << s.omega_h << " omega_alpha=" << s.omega_alpha;
  if (s.with_flap) {
    name << " c=" << s.c << " x_beta=" << s.x_beta << " r_beta^2=" << s.r_beta_squared
         << " omega_beta=" << s.omega_beta;
  }
  if (s.gust) name << " gust=wg";
  return name.str();
}

void AddControlInputs(const TypicalSectionParameters& s, ModalStructure* structure) {
  const int n = structure->num_structural();
  std::vector<double> hinge_stiffness;
  if (s.hinge_drive) {
    structure->control_surfaces.push_back("flap_drive");
    hinge_stiffness.push_back(-structure->stiffness(2, 2));
  }
  if (s.le_flap) structure->control_surfaces.push_back("le_flap");
  if (s.te_flap) structure->control_surfaces.push_back("te_flap");
  const int n_c = structure->num_controls();
  structure->mass_sc = Eigen::MatrixXd::Zero(n, n_c);
  structure->damping_sc = Eigen::MatrixXd::Zero(n, n_c);
  structure->stiffness_sc = Eigen::MatrixXd::Zero(n, n_c);
  if (s.hinge_drive) structure->stiffness_sc(2, 0) = hinge_stiffness.front();
}

// Theodorsen's flap column (rows h/b and alpha, and beta for a 3-DOF section) for a
// trailing-edge flap hinged at c.
Eigen::VectorXcd FlapColumn(const TypicalSectionParameters& s, double c, double k) {
  TypicalSectionParameters with_flap = s;
  with_flap.with_flap = true;
  with_flap.c = c;
  const Eigen::MatrixXcd q = AerodynamicMatrix(with_flap, ComputeTFunctions(s.a, c), k);
  return q.col(2).head(s.with_flap ? 3 : 2);
}

// The gust angle's column: the flat-plate loading of the steady pitch column, times S_LE(k).
Eigen::VectorXcd GustColumn(const TypicalSectionParameters& s, const TFunctions& t, double k) {
  Eigen::VectorXcd column =
      2.0 * kPi * LeadingEdgeSearsFunction(k, s.circulation) * CirculationLever(s, t);
  column(0) *= -1.0;  // the generalized force of h/b is -b L
  return column;
}

Eigen::MatrixXcd WithInputColumns(const TypicalSectionParameters& s, const TFunctions& t,
                                  const Eigen::MatrixXcd& q, double k) {
  std::vector<Eigen::VectorXcd> columns;
  if (s.hinge_drive) columns.push_back(Eigen::VectorXcd::Zero(q.rows()));
  if (s.le_flap) {
    columns.push_back(-q.col(1) + (s.le_hinge - s.a) * q.col(0) + FlapColumn(s, s.le_hinge, k));
  }
  if (s.te_flap) columns.push_back(FlapColumn(s, s.te_hinge, k));
  if (s.gust) columns.push_back(GustColumn(s, t, k));
  Eigen::MatrixXcd result(q.rows(), q.cols() + static_cast<Eigen::Index>(columns.size()));
  result.leftCols(q.cols()) = q;
  for (std::size_t j = 0; j < columns.size(); ++j) result.col(q.cols() + j) = columns[j];
  return result;
}

}  // namespace

std::complex<double> TheodorsenFunction(double k, CirculationModel model) {
  if (!(k >= 0.0) || !std::isfinite(k)) {
    std::ostringstream msg;
    msg << "TheodorsenFunction: reduced frequency must be finite and >= 0; found k = " << k;
    throw std::invalid_argument(msg.str());
  }
  return model == CirculationModel::kExact ? ExactTheodorsen(k) : JonesTheodorsen(k);
}

std::complex<double> SearsFunction(double k, CirculationModel model) {
  if (!(k >= 0.0) || !std::isfinite(k)) {
    std::ostringstream msg;
    msg << "SearsFunction: reduced frequency must be finite and >= 0; found k = " << k;
    throw std::invalid_argument(msg.str());
  }
  const double j0 = std::cyl_bessel_j(0.0, k), j1 = std::cyl_bessel_j(1.0, k);
  return TheodorsenFunction(k, model) * Complex(j0, -j1) + Complex(0.0, j1);
}

std::complex<double> LeadingEdgeSearsFunction(double k, CirculationModel model) {
  return SearsFunction(k, model) * std::polar(1.0, -k);
}

double KussnerFunction(double s) {
  if (std::isnan(s)) throw std::invalid_argument("KussnerFunction: s is NaN");
  if (s < 0.0) return 0.0;
  return 1.0 - 0.5 * std::exp(-0.13 * s) - 0.5 * std::exp(-s);
}

TFunctions ComputeTFunctions(double a, double c) {
  if (!(c >= -1.0 && c <= 1.0)) {
    std::ostringstream msg;
    msg << "ComputeTFunctions: flap hinge c must lie in [-1, 1]; found c = " << c;
    throw std::invalid_argument(msg.str());
  }
  const double s = std::sqrt(1.0 - c * c);
  const double A = std::acos(c);
  const double c2 = c * c;
  TFunctions t;
  t.T1 = -(2.0 + c2) * s / 3.0 + c * A;
  t.T3 = -(0.125 + c2) * A * A + 0.25 * c * s * A * (7.0 + 2.0 * c2) -
         0.125 * (1.0 - c2) * (5.0 * c2 + 4.0);
  t.T4 = -A + c * s;
  t.T5 = -(1.0 - c2) - A * A + 2.0 * c * s * A;
  t.T7 = -(0.125 + c2) * A + 0.125 * c * s * (7.0 + 2.0 * c2);
  t.T8 = -s * (2.0 * c2 + 1.0) / 3.0 + c * A;
  t.T9 = 0.5 * (s * s * s / 3.0 + a * t.T4);
  t.T10 = s + A;
  t.T11 = A * (1.0 - 2.0 * c) + s * (2.0 - c);
  t.T12 = s * (2.0 + c) - A * (2.0 * c + 1.0);
  t.T13 = 0.5 * (-t.T7 - (c - a) * t.T1);
  return t;
}

TypicalSectionParameters HodgesPierceSection() {
  TypicalSectionParameters s;
  s.with_flap = false;
  s.semichord = 1.0;
  s.reference_density = 1.225;
  s.mass_ratio = 20.0;
  s.a = -0.2;
  s.x_alpha = 0.1;
  s.r_alpha_squared = 0.24;
  s.omega_alpha = 100.0;
  s.omega_h = 40.0;
  return s;
}

TypicalSectionParameters FlapSection() {
  TypicalSectionParameters s;
  s.with_flap = true;
  s.semichord = 1.0;
  s.reference_density = 1.225;
  s.mass_ratio = 40.0;
  s.a = -0.4;
  s.c = 0.6;
  s.x_alpha = 0.2;
  s.x_beta = 0.0125;
  s.r_alpha_squared = 0.25;
  s.r_beta_squared = 0.00625;
  s.omega_h = 50.0;
  s.omega_alpha = 100.0;
  s.omega_beta = 300.0;
  return s;
}

AeroelasticPlant MakeTypicalSection(const TypicalSectionParameters& parameters,
                                    const std::vector<double>& reduced_frequencies) {
  CheckParameters(parameters);
  CheckReducedFrequencies(reduced_frequencies);
  const TypicalSectionParameters& s = parameters;
  const double b = s.semichord;
  const double m = s.mass_ratio * kPi * s.reference_density * b * b;
  const int n = s.with_flap ? 3 : 2;

  AeroelasticPlant plant;
  plant.name = DescribeSection(s);
  plant.structure.coordinates = {"h/b", "alpha"};
  if (s.with_flap) plant.structure.coordinates.push_back("beta");
  plant.structure.coordinate_units = {"1", "rad"};
  if (s.with_flap) plant.structure.coordinate_units.push_back("rad");
  plant.structure.mass = StructuralMass(s, m);
  plant.structure.damping = Eigen::MatrixXd::Zero(n, n);
  plant.structure.stiffness = StructuralStiffness(s, m);
  AddControlInputs(s, &plant.structure);
  if (s.gust) plant.structure.gust_inputs.push_back("wg");
  const std::string not_definite = DescribeNotPositiveDefinite(plant.structure.mass);
  if (!not_definite.empty()) {
    throw std::invalid_argument("typical section: mass " + not_definite +
                                " (check x_alpha, r_alpha^2, x_beta, r_beta^2)");
  }
  plant.reference.semichord = b;
  plant.reference.reference_area = b * b;

  const TFunctions t = ComputeTFunctions(s.a, s.with_flap ? s.c : 1.0);
  AeroTable table;
  table.mach = 0.0;
  table.reduced_frequencies = reduced_frequencies;
  table.num_gust_columns = plant.structure.num_gusts();
  for (double k : reduced_frequencies) {
    table.matrices.push_back(WithInputColumns(s, t, AerodynamicMatrix(s, t, k), k));
  }
  plant.tables.push_back(std::move(table));
  return plant;
}

}  // namespace adam
