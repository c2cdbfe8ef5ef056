#pragma once
// A straight, uniform cantilever wing as a chain of typical sections (strip theory): the large,
// sparse aeroelastic plant that exercises the sparse (KLU) simulation path. SI units throughout
// (m, kg, s, N, rad).
//
// Geometry: span L along y from the clamped root (y = 0) to the free tip (y = L), N nodes at
// y_i = i dy, dy = L / N, i = 1..N (node 0 is the clamped root). Each node carries the section
// coordinates of models/typical_section.h: plunge h_i / b (positive down, nondimensional on the
// semichord b) and pitch theta_i [rad] (nose up) about the elastic axis, ordered
// q = {h_1/b, theta_1, h_2/b, theta_2, ..., h_N/b, theta_N} ("h/b_1", "theta_1", ...).
//
// Strips: node i stands for the strip |y - y_i| <= dy/2 inside [0, L], width w_i = dy, and
// w_N = dy/2 at the tip: the trapezoidal rule on the nodes. (The root's half strip belongs to
// the clamped node 0, which neither moves nor enters the equations.) Every spanwise integral,
// mass and aerodynamics alike, uses these weights; equal widths with a full tip strip would
// make the frequencies converge at first order only.
//
// Mass, per node (block diagonal):  w_i [[m b^2, S b], [S b, I_alpha]],
//   S = m x_alpha b (static unbalance per unit span), I_alpha = I_cg + m (x_alpha b)^2 the
//   pitch inertia about the elastic axis.
// Bending, U = EI/2 int h''^2 dy by the trapezoidal rule on nodal curvatures,
//   kappa_r = (h_{r-1} - 2 h_r + h_{r+1}) / dy^2,  r = 0..N-1,
// with the clamped root h_0 = 0 and the slope h'(0) = 0 through the ghost node h_{-1} = h_1
// (so kappa_0 = 2 h_1 / dy^2, trapezoidal weight 1/2), and the free tip's zero moment
// kappa_N = 0 (its ghost h_{N+1} = 2 h_N - h_{N-1}); zero shear at the tip is then the natural
// boundary condition. K_hh = EI b^2 dy D2^T diag(1/2, 1, ..., 1) D2 is the classical
// pentadiagonal [1 -4 6 -4 1] / dy^4 stencil with those ghost nodes, second order in dy.
// Torsion, U = GJ/2 int theta'^2 dy on element gradients (theta_e - theta_{e-1}) / dy,
// e = 1..N, theta_0 = 0, free tip natural: K_tt = GJ dy D1^T D1 (tridiagonal). Its discrete
// frequencies are exact in closed form: omega_n = (2 / dy) sin(k_n dy / 2) sqrt(GJ / I_alpha),
// k_n = (2n - 1) pi / (2L), when x_alpha = 0 uncouples it from bending.
// K is banded (bandwidth 4 coordinates). Damping, when asked for, is stiffness-proportional:
// C = beta K damps each in-vacuo mode by zeta = beta omega / 2. The discretisation's highest
// modes (omega_max ~ 4 sqrt(EI / m) / dy^2, 3.4e6 rad/s at N = 240) are artefacts of the
// grid; undamped, they make an implicit integrator hold its step near 1 / omega_max, and with
// beta = 2e-4 s they are overdamped (zeta = 1 at 1e4 rad/s) while the first bending and
// torsion modes get 0.5 % and 0.9 %.
//
// Aerodynamics: strip theory, each strip the 2-DOF typical section's Theodorsen loads
// (MakeTypicalSection with the wing's a, b and C(k)) times its width; no spanwise induction.
// Trailing-edge flaps (prescribed, massless control surfaces "flap_1", "flap_2", ...) each
// span [from, to] x L and are hinged at flap_hinge; a flap's column on node i is the section's
// flap column (Theodorsen's Q_beta) times the length of the flap inside node i's strip, the
// same quadrature as the structure's (an edge inside a strip takes the strip's part). The gust
// input "wg" is a vertical gust uniform along the span, its angle w_g / V taken where it meets
// the leading edge (the section's column, Sears' S_LE(k)) times each strip's width.
// With reference_area = b^2 [m^2] the table is Q(ik) = blockdiag(w_i Qhat(ik)), so its entries
// carry the strip width [m]: F = q_dyn b^2 Q xi gives, per node, the generalized force of h/b
// (b times the strip's downward force, [N m]) and its pitching moment about the EA [N m].
//
// The Roger state space of this plant (models/aeroelastic_state_space.h) is sparse: A2 is
// block diagonal, so M - q_dyn A_ref (b/V)^2 A2 is block diagonal and its inverse times the
// banded K stays banded; A has O(n) nonzeros.
#include <vector>

#include "models/aeroelastic_plant.h"
#include "models/typical_section.h"

namespace adam {

// The defaults are the Goland wing (Goland 1945; the SI values as tabulated by Patil, Hodges &
// Cesnik 2001), a 20 ft x 6 ft uniform cantilever, its 8.64 kg m pitch inertia read as about
// the CG. (Sources differ on that point; read about the EA, the strip-theory flutter speed at
// rho = 1.02 kg/m^3 rises from 137.4 to 146.7 m/s, against Goland's 137.2 m/s.)
// A trailing-edge flap over [from_fraction, to_fraction] x span, 0 <= from < to <= 1.
struct BeamWingFlap {
  double from_fraction = 0.0;
  double to_fraction = 1.0;
};

struct BeamWingParameters {
  int num_strips = 20;                       // N, >= 1
  double span_m = 6.096;                     // L
  double semichord_m = 0.9144;               // b (chord 1.8288 m)
  double mass_per_length_kg_m = 35.71;       // m
  double pitch_inertia_cg_kg_m = 8.64;       // I_cg: about the CG, per unit span [kg m^2/m]
  double elastic_axis = -0.34;               // a, semichords from mid-chord, aft positive (33 %)
  double x_alpha = 0.2;                      // CG aft of the EA, semichords (CG at 43 % chord)
  double bending_stiffness_n_m2 = 9.77e6;    // EI
  double torsional_stiffness_n_m2 = 0.987e6; // GJ
  double stiffness_damping_s = 0.0;          // beta of C = beta K, >= 0
  CirculationModel circulation = CirculationModel::kExact;
  std::vector<BeamWingFlap> flaps;           // control surfaces "flap_1", ... in this order
  double flap_hinge = 0.6;                   // semichords from mid-chord, in (-1, 1)
  bool gust = false;                         // a gust column "wg"
};

// Throws std::invalid_argument naming the field ("beam wing: span_m must be > 0; found -1")
// for a parameter out of range, and for reduced frequencies that are not finite, >= 0 and
// strictly increasing.
AeroelasticPlant MakeBeamWing(const BeamWingParameters& parameters,
                              const std::vector<double>& reduced_frequencies);

}  // namespace adam
