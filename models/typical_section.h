#pragma once
// Typical-section models with Theodorsen's unsteady aerodynamics (NACA Report 496), in the
// sign convention of Bisplinghoff-Ashley-Halfman and Hodges & Pierce: positions from mid-chord
// in semichords, positive aft (elastic axis a, flap hinge c); plunge h positive down, pitch
// alpha nose up, flap beta trailing edge down; coordinates q = {h/b, alpha[, beta]}.
// Per unit span M q'' + K q = q_dyn b^2 Qhat(ik) q, so reference_area = b^2 [length^2].
#include <complex>
#include <vector>

#include "models/aeroelastic_plant.h"

namespace adam {

enum class CirculationModel {
  kExact,  // C(k) = H1(2)(k) / (H1(2)(k) + i H0(2)(k)) from Bessel functions, C(0) = 1
  kJones,  // R.T. Jones: C(p) = 1 - 0.165 p/(p + 0.0455) - 0.335 p/(p + 0.3)
};

// Theodorsen's function at reduced frequency k >= 0.
std::complex<double> TheodorsenFunction(double k, CirculationModel model);

// Sears' function for a sinusoidal vertical gust w_g e^(i w t) convected at U, the gust taken
// at mid-chord: lift 2 pi rho U b w_g S(k), acting at the quarter chord,
//   S(k) = C(k) [J0(k) - i J1(k)] + i J1(k),   S(0) = 1.
// The chordwise loading is the flat plate's at every k (the Kussner-Schwarz coefficients of
// the series terms vanish by the Bessel recurrence), so every load scales with S(k).
std::complex<double> SearsFunction(double k, CirculationModel model);
// The same with the gust taken where it meets the leading edge, one semichord earlier:
// S_LE(k) = S(k) e^(-ik). It is the causal one (its indicial response is Kussner's function,
// zero before the gust arrives) and smooth (S_LE -> e^(-i pi/4) / sqrt(2 pi k), while the phase
// of S turns like e^(ik)), which is why rational fits approximate it well (max error 0.03 with
// Roger lags 0.1, 0.3, 0.8 on k in [0, 3]) and the mid-chord S(k) poorly (0.18).
std::complex<double> LeadingEdgeSearsFunction(double k, CirculationModel model);

// Kussner's sharp-edged-gust lift function in R.T. Jones's form, the gust front at the leading
// edge at s = 0: psi(s) = 1 - 0.5 e^(-0.13 s) - 0.5 e^(-s), s = U t / b >= 0 (semichords
// travelled); psi = 0 for s < 0.
double KussnerFunction(double s);

// Theodorsen's T-functions for hinge c and elastic axis a (semichords from mid-chord).
struct TFunctions {
  double T1, T3, T4, T5, T7, T8, T9, T10, T11, T12, T13;
};
TFunctions ComputeTFunctions(double a, double c);

struct TypicalSectionParameters {
  bool with_flap = false;     // 2-DOF pitch-plunge, or 3-DOF with a trailing-edge flap
  double semichord = 1.0;     // b [length]
  double mass_ratio = 20.0;   // mu = m / (pi rho_ref b^2)
  double reference_density = 1.225;  // rho_ref that defines mu [mass/length^3]
  double a = -0.2;            // elastic axis
  double c = 0.6;             // flap hinge (3-DOF)
  double x_alpha = 0.1;       // CG aft of EA [semichords]
  double r_alpha_squared = 0.24;
  double x_beta = 0.0;        // flap CG aft of hinge [semichords]
  double r_beta_squared = 0.0;
  double omega_h = 40.0, omega_alpha = 100.0, omega_beta = 300.0;  // uncoupled [rad/time]
  CirculationModel circulation = CirculationModel::kExact;

  // Control inputs d (massless, so M_sc = C_sc = 0), in this order when present:
  //  - hinge drive (3-DOF only) "flap_drive": the flap's hinge spring is anchored to an
  //    actuator at angle d instead of to the wing, so the hinge moment is K_beta (d - beta):
  //    K_sc = -K_beta on the beta row, no aerodynamic column (the air sees beta, not d);
  //  - prescribed leading-edge flap "le_flap" hinged at x = le_hinge (semichords from
  //    mid-chord, forward part rotating, leading edge down positive). Thin-airfoil theory is
  //    linear in the camber line, and that camber line equals a nose-down pitch of the whole
  //    chord about le_hinge plus a trailing-edge flap hinged there, so its column of Qhat is
  //    -Q_alpha + (le_hinge - a) Q_h/b + Q_beta(c = le_hinge);
  //  - prescribed trailing-edge flap "te_flap" hinged at x = te_hinge (trailing edge down):
  //    Theodorsen's flap column Q_beta(c = te_hinge).
  bool hinge_drive = false;
  bool le_flap = false, te_flap = false;
  double le_hinge = -0.6, te_hinge = 0.6;

  // Gust input "wg" (after the control inputs): the gust angle w_g / V [rad] of a vertical
  // gust (upward positive) where it meets the leading edge. Its column of Qhat is the steady
  // pitch column (a gust angle is an angle of attack in steady flow) times S_LE(k): lift
  // 2 pi rho U b w_g S_LE, moment about the EA b (a + 1/2) times the lift, flap hinge moment
  // -rho U^2 b^2 T12 S_LE w_g / U (the flat-plate loading over the flap).
  bool gust = false;
};

// The sections of the shipped models (models/hodges_pierce, models/flap_3dof), b = 1 m,
// rho_ref = 1.225 kg/m^3, omega_alpha = 100 rad/s:
//  Hodges & Pierce 2-DOF: a = -1/5, x_alpha = 1/10, mu = 20, r_alpha^2 = 6/25,
//    omega_h / omega_alpha = 2/5;
//  3-DOF with flap: mu = 40, a = -0.4, c = 0.6, x_alpha = 0.2, x_beta = 0.0125,
//    r_alpha^2 = 0.25, r_beta^2 = 0.00625, omega_h = 50, omega_beta = 300 rad/s.
TypicalSectionParameters HodgesPierceSection();
TypicalSectionParameters FlapSection();

// Structural matrices (M, K, no damping) and a table of Qhat(ik) at the given k, built from the
// closed forms; names the coordinates "h/b", "alpha" and "beta", the control inputs and the
// gust input above.
AeroelasticPlant MakeTypicalSection(const TypicalSectionParameters& parameters,
                                    const std::vector<double>& reduced_frequencies);

}  // namespace adam
