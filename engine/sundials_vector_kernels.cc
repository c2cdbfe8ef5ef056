#include "engine/sundials_vector_kernels.h"

#include <Eigen/Core>

#include <cmath>

namespace adam {
namespace {

using Array = Eigen::Map<Eigen::ArrayXd>;

Array View(N_Vector v) { return {NV_DATA_S(v), static_cast<Eigen::Index>(NV_LENGTH_S(v))}; }

void LinearSum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  View(z) = a * View(x) + b * View(y);
}
void Const(realtype c, N_Vector z) { View(z).setConstant(c); }
void Prod(N_Vector x, N_Vector y, N_Vector z) { View(z) = View(x) * View(y); }
void Div(N_Vector x, N_Vector y, N_Vector z) { View(z) = View(x) / View(y); }
void Scale(realtype c, N_Vector x, N_Vector z) { View(z) = c * View(x); }
void Abs(N_Vector x, N_Vector z) { View(z) = View(x).abs(); }
void Inv(N_Vector x, N_Vector z) { View(z) = View(x).inverse(); }
void AddConst(N_Vector x, realtype b, N_Vector z) { View(z) = View(x) + b; }
realtype DotProd(N_Vector x, N_Vector y) { return (View(x) * View(y)).sum(); }
realtype MaxNorm(N_Vector x) { return NV_LENGTH_S(x) > 0 ? View(x).abs().maxCoeff() : 0.0; }
realtype WSqrSum(N_Vector x, N_Vector w) { return (View(x) * View(w)).square().sum(); }
realtype WrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(WSqrSum(x, w) / static_cast<double>(NV_LENGTH_S(x)));
}
realtype WSqrSumMask(N_Vector x, N_Vector w, N_Vector id) {
  return (View(id) > 0.0).select((View(x) * View(w)).square(), 0.0).sum();
}
realtype WrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(WSqrSumMask(x, w, id) / static_cast<double>(NV_LENGTH_S(x)));
}
realtype Min(N_Vector x) { return View(x).minCoeff(); }
realtype Wl2Norm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w)); }
realtype L1Norm(N_Vector x) { return View(x).abs().sum(); }

// z = sum_i c_i X_i (z may be X_0, as CVODE's interpolation uses it).
int LinearCombination(int nv, realtype* c, N_Vector* X, N_Vector z) {
  Array out = View(z);
  if (X[0] == z) {
    out *= c[0];
  } else {
    out = c[0] * View(X[0]);
  }
  for (int i = 1; i < nv; ++i) out += c[i] * View(X[i]);
  return 0;
}

// Z_i = a_i x + Y_i.
int ScaleAddMulti(int nv, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < nv; ++i) View(Z[i]) = a[i] * View(x) + View(Y[i]);
  return 0;
}

}  // namespace

void InstallOptimisedSerialKernels(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = LinearSum;
  ops->nvconst = Const;
  ops->nvprod = Prod;
  ops->nvdiv = Div;
  ops->nvscale = Scale;
  ops->nvabs = Abs;
  ops->nvinv = Inv;
  ops->nvaddconst = AddConst;
  ops->nvdotprod = DotProd;
  ops->nvmaxnorm = MaxNorm;
  ops->nvwrmsnorm = WrmsNorm;
  ops->nvwrmsnormmask = WrmsNormMask;
  ops->nvmin = Min;
  ops->nvwl2norm = Wl2Norm;
  ops->nvl1norm = L1Norm;
  ops->nvlinearcombination = LinearCombination;
  ops->nvscaleaddmulti = ScaleAddMulti;
  ops->nvdotprodlocal = DotProd;
  ops->nvmaxnormlocal = MaxNorm;
  ops->nvminlocal = Min;
  ops->nvl1normlocal = L1Norm;
  ops->nvwsqrsumlocal = WSqrSum;
  ops->nvwsqrsummasklocal = WSqrSumMask;
}

}  // namespace adam
