#include "engine/simulator.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "engine/errors.h"
#include "engine/sundials_vector_kernels.h"

namespace adam {
namespace {

// CVODE re-evaluates the Jacobian every msbj steps; A is constant, so never (an int64 margin
// keeps nstlj + msbj from overflowing).
constexpr long kNeverReevaluateJacobian = 1L << 40;
// See AttachLinearSolver (modal case).
constexpr double kAlwaysSolveEpsLin = 1e-300;
// CVODE's Newton test (default coefficient 0.1) asks for a second iteration whenever it has no
// convergence-rate estimate, and without a setup call it resets the estimate every step. With
// the exact modal solve of a linear system the first iterate is already the solution to
// round-off (cond(V) eps <= 1e-8 relative), so a looser test only skips the confirming
// iteration: 1.5 -> 1.1 iterations per step on the benchmark, same accuracy.
constexpr double kModalNonlinConvCoef = 1.0;
// Sparse storage (KLU, sparse right-hand side) pays off below this fill and above this size.
constexpr double kMaxSparseDensity = 0.10;
constexpr int kMinSparseStates = 200;

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, sunindextype>;

// ---- RAII for SUNDIALS objects ---------------------------------------------------------------

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

std::string ReturnFlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string result = name ? name : "CV_UNKNOWN";
  std::free(name);
  return result;
}

std::string AdviceFor(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK:
      return "raise max_steps, or check that the system is not unstable or too stiff for rtol";
    case CV_TOO_MUCH_ACC:
      return "loosen rtol/atol: they are below what double precision can deliver";
    case CV_ERR_FAILURE:
      return "the input may be discontinuous or non-smooth between outputs; model the jump as "
             "an event, or loosen rtol/atol";
    case CV_CONV_FAILURE:
      return "Newton did not converge; the system may be extremely stiff or the input "
             "discontinuous; try linear_solver dense";
    case CV_LSETUP_FAIL:
    case CV_LSOLVE_FAIL:
      return "I - gamma A is singular (an eigenvalue of A near 1/gamma, i.e. a fast unstable "
             "mode); check A, or try another linear_solver";
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
      return "the right-hand side failed; check that the input function returns finite values "
             "of the right size";
    default:
      return "check the options (tolerances, time span) and the system matrices";
  }
}

void ThrowIfInvalid(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Simulator: " + what);
}

template <typename T>
std::string Str(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// ---- Modal decomposition ----------------------------------------------------------------------
//
// With A = V Lambda V^-1 (eigenvalues ordered: r real ones, then one representative lambda_j
// with Im > 0 of each conjugate pair), the real basis
//   Q = [v_real | 2 Re v_pair | -2 Im v_pair],   P = Q^-1 = [w_real; Re w_pair; Im w_pair]
// (w the rows of V^-1) gives, for real b,
//   (I - gamma A)^-1 b = Q S P b,  S: u_i /= (1 - gamma lambda_i) on the real part,
//   (u_re + i u_im) /= (1 - gamma lambda_j) on each pair,
// i.e. two real n x n products plus O(n) work for a new gamma.
struct ModalDecomposition {
  Eigen::VectorXd real_eigenvalues;
  Eigen::VectorXcd pair_eigenvalues;   // Im > 0
  Eigen::MatrixXd basis;                // Q
  Eigen::MatrixXd inverse_basis;        // P
  double condition = 0.0;               // ||Q||_1 ||Q^-1||_1
};

// Returns nothing (and the reason) when A is defective or its eigenvectors ill-conditioned.
std::optional<ModalDecomposition> DecomposeModally(const Eigen::MatrixXd& A,
                                                   std::string* refusal) {
  const Eigen::Index n = A.rows();
  Eigen::EigenSolver<Eigen::MatrixXd> eigen(A, /*computeEigenvectors=*/true);
  if (eigen.info() != Eigen::Success) {
    *refusal = "eigenvalue iteration did not converge";
    return std::nullopt;
  }
  const Eigen::VectorXcd& lambda = eigen.eigenvalues();
  const Eigen::MatrixXcd& V = eigen.eigenvectors();
  // Eigen's real Schur form gives exactly real eigenvalues for its 1x1 blocks and exact
  // conjugate pairs for its 2x2 blocks, so the signs of Im sort them without a tolerance.
  std::vector<Eigen::Index> real_index, pair_index;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (lambda[i].imag() == 0.0) real_index.push_back(i);
    if (lambda[i].imag() > 0.0) pair_index.push_back(i);
  }
  const auto num_real = static_cast<Eigen::Index>(real_index.size());
  const auto num_pairs = static_cast<Eigen::Index>(pair_index.size());
  if (num_real + 2 * num_pairs != n) {
    *refusal = "eigenvalues are not in conjugate pairs";
    return std::nullopt;
  }
  ModalDecomposition modal;
  modal.real_eigenvalues.resize(num_real);
  modal.pair_eigenvalues.resize(num_pairs);
  modal.basis.resize(n, n);
  for (Eigen::Index i = 0; i < num_real; ++i) {
    modal.real_eigenvalues[i] = lambda[real_index[i]].real();
    modal.basis.col(i) = V.col(real_index[i]).real();
  }
  for (Eigen::Index j = 0; j < num_pairs; ++j) {
    modal.pair_eigenvalues[j] = lambda[pair_index[j]];
    modal.basis.col(num_real + j) = 2.0 * V.col(pair_index[j]).real();
    modal.basis.col(num_real + num_pairs + j) = -2.0 * V.col(pair_index[j]).imag();
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(modal.basis);
  if (!lu.isInvertible()) {
    *refusal = "cond(V) = inf: A is defective (eigenvectors linearly dependent)";
    return std::nullopt;
  }
  modal.inverse_basis = lu.inverse();
  modal.condition = modal.basis.cwiseAbs().colwise().sum().maxCoeff() *
                    modal.inverse_basis.cwiseAbs().colwise().sum().maxCoeff();
  if (!std::isfinite(modal.condition) || modal.condition > kMaxModalCondition) {
    std::ostringstream reason;
    reason.precision(2);
    reason << "cond(V) = " << modal.condition << " > " << kMaxModalCondition;
    *refusal = reason.str();
    return std::nullopt;
  }
  return modal;
}

// Content of the custom "modal" SUNLinearSolver. It is matrix-embedded: CVODE passes no matrix
// and never calls setup, and the solver reads the current gamma from CVODE at each solve, so
// the solution is exact for the gamma of the step (no stale-matrix rescaling needed).
struct ModalSolver {
  const ModalDecomposition* modal = nullptr;
  void* cvode_mem = nullptr;
  double gamma = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd real_factor;      // 1 / (1 - gamma lambda)
  Eigen::VectorXcd pair_factor;
  Eigen::VectorXd work;
  long refreshes = 0;

  bool Refresh(double new_gamma) {
    gamma = new_gamma;
    ++refreshes;
    real_factor = (1.0 - gamma * modal->real_eigenvalues.array()).inverse();
    pair_factor = (1.0 - gamma * modal->pair_eigenvalues.array()).inverse();
    return real_factor.allFinite() && pair_factor.allFinite();
  }

  int Solve(const double* b, double* x) {
    double current_gamma = 0.0;
    if (CVodeGetCurrentGamma(cvode_mem, &current_gamma) != CV_SUCCESS) return SUNLS_MEM_NULL;
    if (current_gamma != gamma && !Refresh(current_gamma)) return SUNLS_PACKAGE_FAIL_REC;
    const Eigen::Index n = modal->basis.rows();
    const Eigen::Index r = real_factor.size(), p = pair_factor.size();
    work.noalias() = modal->inverse_basis * Eigen::Map<const Eigen::VectorXd>(b, n);
    work.head(r).array() *= real_factor.array();
    for (Eigen::Index j = 0; j < p; ++j) {
      const std::complex<double> u =
          pair_factor[j] * std::complex<double>(work[r + j], work[r + p + j]);
      work[r + j] = u.real();
      work[r + p + j] = u.imag();
    }
    Eigen::Map<Eigen::VectorXd>(x, n).noalias() = modal->basis * work;
    return SUNLS_SUCCESS;
  }
};

extern "C" {
SUNLinearSolver_Type ModalGetType(SUNLinearSolver) { return SUNLINEARSOLVER_MATRIX_EMBEDDED; }
SUNLinearSolver_ID CustomGetId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int ModalSolve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  return static_cast<ModalSolver*>(S->content)
      ->Solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x));
}
// The modal solve is exact, so CVODE's weights do not change it; accepting them spares CVODE
// the weighted mean it would otherwise compute at every solve to rescale an iterative tolerance.
int ModalSetScalingVectors(SUNLinearSolver, N_Vector, N_Vector) { return SUNLS_SUCCESS; }
int CustomFree(SUNLinearSolver S) {
  S->content = nullptr;   // owned by the C++ side
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}
}

// A SUNLinearSolver whose content the C++ side owns; `setup` and `set_scaling` may be null.
LinearSolverPtr MakeCustomLinearSolver(
    void* content, SUNContext ctx, SUNLinearSolver_Type (*get_type)(SUNLinearSolver),
    int (*setup)(SUNLinearSolver, SUNMatrix),
    int (*solve)(SUNLinearSolver, SUNMatrix, N_Vector, N_Vector, realtype),
    int (*set_scaling)(SUNLinearSolver, N_Vector, N_Vector)) {
  LinearSolverPtr solver(SUNLinSolNewEmpty(ctx));
  if (!solver) throw NumericalError("CVODE setup failed: SUNLinSolNewEmpty returned null");
  solver->content = content;
  solver->ops->gettype = get_type;
  solver->ops->getid = CustomGetId;
  solver->ops->setup = setup;
  solver->ops->solve = solve;
  solver->ops->setscalingvectors = set_scaling;
  solver->ops->free = CustomFree;
  return solver;
}

LinearSolverPtr MakeModalLinearSolver(ModalSolver* content, SUNContext ctx) {
  return MakeCustomLinearSolver(content, ctx, ModalGetType, nullptr, ModalSolve,
                                ModalSetScalingVectors);
}

// Dense LU of I - gamma A with Eigen (blocked, vectorised): Debian's SUNLinSol_Dense, like the
// rest of its SUNDIALS build, is compiled without optimisation (with it the 100-state benchmark
// ran 235x the exact recursion; with this, 41x).
struct DenseLu {
  Eigen::Index n = 0;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

extern "C" {
SUNLinearSolver_Type DenseLuGetType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
int DenseLuSetup(SUNLinearSolver S, SUNMatrix M) {
  auto* self = static_cast<DenseLu*>(S->content);
  self->lu.compute(Eigen::Map<const Eigen::MatrixXd>(SUNDenseMatrix_Data(M), self->n, self->n));
  // Partial pivoting meets an exactly zero pivot only for a singular matrix: recoverable, CVODE
  // retries with a smaller step (a new gamma).
  return (self->lu.matrixLU().diagonal().array() == 0.0).any() ? SUNLS_LUFACT_FAIL
                                                               : SUNLS_SUCCESS;
}
int DenseLuSolve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  auto* self = static_cast<DenseLu*>(S->content);
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(x), self->n) =
      self->lu.solve(Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(b), self->n));
  return SUNLS_SUCCESS;
}
}

LinearSolverPtr MakeDenseLuLinearSolver(DenseLu* content, SUNContext ctx) {
  return MakeCustomLinearSolver(content, ctx, DenseLuGetType, DenseLuSetup, DenseLuSolve, nullptr);
}

// CSC copy of A with every diagonal entry stored (zero or not), so that forming I - gamma A in
// place never changes the sparsity pattern KLU analysed.
SparseMatrix SparseWithDiagonal(const Eigen::MatrixXd& A) {
  std::vector<Eigen::Triplet<double, sunindextype>> entries;
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    entries.emplace_back(j, j, 0.0);
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      if (A(i, j) != 0.0) entries.emplace_back(i, j, A(i, j));
  }
  SparseMatrix sparse(A.rows(), A.cols());
  sparse.setFromTriplets(entries.begin(), entries.end());
  sparse.makeCompressed();
  return sparse;
}

void CopyIntoSunSparse(const SparseMatrix& from, SUNMatrix to) {
  const auto nnz = static_cast<std::size_t>(from.nonZeros());
  const auto n = static_cast<std::size_t>(from.cols());
  std::memcpy(SUNSparseMatrix_IndexPointers(to), from.outerIndexPtr(),
              (n + 1) * sizeof(sunindextype));
  std::memcpy(SUNSparseMatrix_IndexValues(to), from.innerIndexPtr(), nnz * sizeof(sunindextype));
  std::memcpy(SUNSparseMatrix_Data(to), from.valuePtr(), nnz * sizeof(double));
}

const char* KindName(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::kDense: return "dense";
    case LinearSolverKind::kKlu: return "klu";
    case LinearSolverKind::kModal: return "modal";
    case LinearSolverKind::kAuto: break;
  }
  return "auto";
}

// Schedule of one periodic event: instant k is offset + k * period.
struct EventClock {
  const PeriodicEvent* event;
  long long k;
  double Instant() const { return event->offset_s + static_cast<double>(k) * event->period_s; }
};

// What an integration needs to know: the system, the options and the chosen linear solver.
struct Problem {
  StateSpace system;
  SimulationOptions options;
  LinearSolverKind kind = LinearSolverKind::kDense;
  std::string description;
  std::optional<ModalDecomposition> modal;
  std::optional<SparseMatrix> sparse_a;   // set when A is sparse: RHS product and KLU
  std::vector<sunindextype> sparse_diagonal;   // position of A(j, j) in sparse_a's values
};

// One CVODE integration: owns the SUNDIALS objects (destroyed in reverse order: CVODE memory
// first, context last) and the state the C callbacks need.
class Integration {
 public:
  Integration(const Problem& problem, const InputFunction& input, double t0,
              const Eigen::VectorXd& x0)
      : problem_(problem), input_(input) {
    const auto n = static_cast<sunindextype>(problem.system.num_states());
    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0) throw NumericalError("SUNContext_Create failed");
    context_.reset(ctx);
    state_.reset(N_VNew_Serial(n, ctx));
    if (!state_) throw NumericalError("CVODE setup failed: N_VNew_Serial returned null");
    InstallOptimisedSerialKernels(state_.get());
    StateMap() = x0;
    cvode_.reset(CVodeCreate(CV_BDF, ctx));
    if (!cvode_) throw NumericalError("CVODE setup failed: CVodeCreate returned null");
    void* mem = cvode_.get();
    Check(CVodeSetErrHandlerFn(mem, &Integration::HandleError, this), "CVodeSetErrHandlerFn");
    Check(CVodeInit(mem, &Integration::Rhs, t0, state_.get()), "CVodeInit");
    Check(CVodeSStolerances(mem, problem.options.rtol, problem.options.atol), "CVodeSStolerances");
    Check(CVodeSetUserData(mem, this), "CVodeSetUserData");
    Check(CVodeSetMaxNumSteps(mem, problem.options.max_steps), "CVodeSetMaxNumSteps");
    AttachLinearSolver(n);
    totals_.linear_solver = problem.description;
  }

  Eigen::Map<Eigen::VectorXd> StateMap() {
    return {N_VGetArrayPointer(state_.get()), problem_.system.num_states()};
  }

  void SetStopTime(double t_stop) { Check(CVodeSetStopTime(cvode_.get(), t_stop), "CVodeSetStopTime"); }

  // Advances to t_out (CV_NORMAL: CVODE's own steps, interpolated at t_out).
  void AdvanceTo(double t_out) {
    double t_reached = 0.0;
    const int flag = CVode(cvode_.get(), t_out, state_.get(), &t_reached, CV_NORMAL);
    if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
    if (flag < 0) ThrowFailure(flag);
  }

  // Restarts from (t, x): a discrete update made the history invalid.
  void Restart(double t, const Eigen::VectorXd& x) {
    double last_step = 0.0;
    Check(CVodeGetLastStep(cvode_.get(), &last_step), "CVodeGetLastStep");
    Accumulate(&totals_);
    StateMap() = x;
    Check(CVodeReInit(cvode_.get(), t, state_.get()), "CVodeReInit");
    if (last_step > 0.0) Check(CVodeSetInitStep(cvode_.get(), last_step), "CVodeSetInitStep");
  }

  Eigen::VectorXd Input(double t) const {
    const int m = problem_.system.num_inputs();
    if (!input_) return Eigen::VectorXd::Zero(m);
    Eigen::VectorXd u = input_(t);
    if (u.size() != m)
      throw std::invalid_argument("Simulator: input function returned " + Str(u.size()) +
                                  " values at t = " + Str(t) + " s, expected " + Str(m) +
                                  " (the system's inputs)");
    return u;
  }

  SolverStatistics Statistics() {
    SolverStatistics result = totals_;
    Accumulate(&result);
    if (problem_.kind == LinearSolverKind::kModal) {
      result.jac_evals = 1;   // the eigendecomposition, done once by the Simulator
      result.linear_setups = modal_solver_.refreshes;
    }
    return result;
  }

 private:
  void AttachLinearSolver(sunindextype n) {
    void* mem = cvode_.get();
    SUNContext ctx = context_.get();
    switch (problem_.kind) {
      case LinearSolverKind::kModal:
        modal_solver_.modal = &*problem_.modal;
        modal_solver_.cvode_mem = mem;
        linear_solver_ = MakeModalLinearSolver(&modal_solver_, ctx);
        Check(CVodeSetLinearSolver(mem, linear_solver_.get(), nullptr), "CVodeSetLinearSolver");
        // CVODE treats a matrix-embedded solver as iterative and, when the residual is below
        // eplifac * (Newton tolerance), takes x = b unsolved, which costs a second Newton
        // iteration; the modal solve is exact and cheap, so always let it solve.
        Check(CVodeSetEpsLin(mem, kAlwaysSolveEpsLin), "CVodeSetEpsLin");
        Check(CVodeSetNonlinConvCoef(mem, kModalNonlinConvCoef), "CVodeSetNonlinConvCoef");
        return;
      case LinearSolverKind::kKlu:
        matrix_.reset(SUNSparseMatrix(n, n, problem_.sparse_a->nonZeros(), CSC_MAT, ctx));
        if (!matrix_) throw NumericalError("CVODE setup failed: SUNSparseMatrix returned null");
        linear_solver_.reset(SUNLinSol_KLU(state_.get(), matrix_.get(), ctx));
        break;
      case LinearSolverKind::kDense:
      case LinearSolverKind::kAuto:
        matrix_.reset(SUNDenseMatrix(n, n, ctx));
        if (!matrix_) throw NumericalError("CVODE setup failed: SUNDenseMatrix returned null");
        dense_lu_.n = n;
        linear_solver_ = MakeDenseLuLinearSolver(&dense_lu_, ctx);
        break;
    }
    if (!linear_solver_) throw NumericalError("CVODE setup failed: linear solver returned null");
    Check(CVodeSetLinearSolver(mem, linear_solver_.get(), matrix_.get()), "CVodeSetLinearSolver");
    Check(CVodeSetLinSysFn(mem, &Integration::LinearSystem), "CVodeSetLinSysFn");
    Check(CVodeSetJacEvalFrequency(mem, kNeverReevaluateJacobian), "CVodeSetJacEvalFrequency");
  }

  void Accumulate(SolverStatistics* into) {
    void* mem = cvode_.get();
    long steps = 0, rhs = 0, jac = 0, setups = 0, etf = 0, nli = 0, ncf = 0;
    Check(CVodeGetNumSteps(mem, &steps), "CVodeGetNumSteps");
    Check(CVodeGetNumRhsEvals(mem, &rhs), "CVodeGetNumRhsEvals");
    Check(CVodeGetNumErrTestFails(mem, &etf), "CVodeGetNumErrTestFails");
    Check(CVodeGetNumNonlinSolvIters(mem, &nli), "CVodeGetNumNonlinSolvIters");
    Check(CVodeGetNumNonlinSolvConvFails(mem, &ncf), "CVodeGetNumNonlinSolvConvFails");
    // The modal solver's counters live outside CVODE and span the whole run (Statistics).
    if (problem_.kind != LinearSolverKind::kModal) {
      Check(CVodeGetNumJacEvals(mem, &jac), "CVodeGetNumJacEvals");
      Check(CVodeGetNumLinSolvSetups(mem, &setups), "CVodeGetNumLinSolvSetups");
    }
    into->steps += steps;
    into->rhs_evals += rhs;
    into->jac_evals += jac;
    into->linear_setups += setups;
    into->error_test_failures += etf;
    into->nonlinear_iterations += nli;
    into->nonlinear_convergence_failures += ncf;
  }

  void Check(int flag, const char* call) {
    if (flag >= 0) return;
    throw NumericalError(std::string("CVODE setup failed in ") + call + ": " +
                         ReturnFlagName(flag) + " (" + last_message_ + ")");
  }

  [[noreturn]] void ThrowFailure(int flag) {
    double t = 0.0;
    CVodeGetCurrentTime(cvode_.get(), &t);
    std::ostringstream msg;
    msg << "CVODE failed at t = " << t << " s: " << ReturnFlagName(flag) << " ("
        << last_message_ << "); advice: " << AdviceFor(flag);
    throw NumericalError(msg.str());
  }

  static int Rhs(realtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Integration*>(user_data);
    try {
      const Eigen::Index n = self->problem_.system.num_states();
      Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), n);
      Eigen::Map<Eigen::VectorXd> xdot(N_VGetArrayPointer(ydot), n);
      if (self->problem_.sparse_a) {
        xdot.noalias() = *self->problem_.sparse_a * x;
      } else {
        xdot.noalias() = self->problem_.system.A * x;
      }
      if (self->problem_.system.num_inputs() > 0) xdot.noalias() += self->problem_.system.B * self->Input(t);
      return 0;
    } catch (...) {
      self->pending_ = std::current_exception();
      return -1;   // unrecoverable: CVODE returns, AdvanceTo rethrows
    }
  }

  // Forms I - gamma A directly (CVODE's default would copy a saved J and scale it with the
  // unoptimised Debian matrix kernels). A is constant, so "re-evaluating J" when CVODE asks
  // (jok false: first call, after a reinit or a convergence failure) is taking A again; it
  // is reported through jcur, which CVODE counts as a Jacobian evaluation.
  static int LinearSystem(realtype, N_Vector, N_Vector, SUNMatrix M, booleantype jok,
                          booleantype* jcur, realtype gamma, void* user_data, N_Vector, N_Vector,
                          N_Vector) {
    const Problem& problem = static_cast<Integration*>(user_data)->problem_;
    if (SUNMatGetID(M) == SUNMATRIX_SPARSE) {
      CopyIntoSunSparse(*problem.sparse_a, M);
      double* values = SUNSparseMatrix_Data(M);
      Eigen::Map<Eigen::ArrayXd>(values, problem.sparse_a->nonZeros()) *= -gamma;
      for (const sunindextype k : problem.sparse_diagonal) values[k] += 1.0;
    } else {
      const Eigen::MatrixXd& A = problem.system.A;
      Eigen::Map<Eigen::MatrixXd> m(SUNDenseMatrix_Data(M), A.rows(), A.cols());
      m = -gamma * A;
      m.diagonal().array() += 1.0;
    }
    *jcur = jok ? SUNFALSE : SUNTRUE;
    return 0;
  }

  static void HandleError(int error_code, const char* module, const char* function, char* msg,
                          void* user_data) {
    if (error_code >= 0) return;   // warnings (e.g. t + h == t) do not stop the run
    auto* self = static_cast<Integration*>(user_data);
    self->last_message_ = std::string(module) + "::" + function + ": " + msg;
  }

  const Problem& problem_;
  const InputFunction& input_;
  std::exception_ptr pending_;
  std::string last_message_;
  SolverStatistics totals_;   // of the finished (re)initialisations
  ModalSolver modal_solver_;
  DenseLu dense_lu_;
  ContextPtr context_;
  VectorPtr state_;
  MatrixPtr matrix_;
  LinearSolverPtr linear_solver_;
  CvodePtr cvode_;
};

}  // namespace

// ---- Simulator --------------------------------------------------------------------------------

struct Simulator::Impl {
  Problem problem;
  std::vector<PeriodicEvent> events;
  double time_tolerance = 0.0;   // instants closer than this coincide

  void ChooseLinearSolver();
  Eigen::Index NumOutputIntervals() const;
  double OutputInstant(long long j) const {
    return problem.options.t_start + static_cast<double>(j) * problem.options.output_step;
  }
  SolverStatistics Run(const Eigen::VectorXd& x0, const InputFunction& input, OutputSink& sink);
};

void Simulator::Impl::ChooseLinearSolver() {
  Problem& p = problem;
  const Eigen::MatrixXd& A = p.system.A;
  const double n = static_cast<double>(A.rows());
  const double density = static_cast<double>((A.array() != 0.0).count()) / (n * n);
  const bool sparse = density < kMaxSparseDensity && A.rows() > kMinSparseStates;
  const LinearSolverKind requested = p.options.linear_solver;
  std::string refusal;
  if (requested == LinearSolverKind::kModal || requested == LinearSolverKind::kAuto) {
    p.modal = DecomposeModally(A, &refusal);
  }
  if (p.modal) {
    p.kind = LinearSolverKind::kModal;
  } else if (requested == LinearSolverKind::kAuto) {
    p.kind = sparse ? LinearSolverKind::kKlu : LinearSolverKind::kDense;
  } else if (requested == LinearSolverKind::kModal) {
    p.kind = LinearSolverKind::kDense;
  } else {
    p.kind = requested;
  }
  p.description = KindName(p.kind);
  if (!refusal.empty()) p.description += " (modal refused: " + refusal + ")";
  if (sparse || p.kind == LinearSolverKind::kKlu) {
    p.sparse_a = SparseWithDiagonal(A);
    for (Eigen::Index j = 0; j < A.cols(); ++j) {
      const sunindextype* begin = p.sparse_a->innerIndexPtr() + p.sparse_a->outerIndexPtr()[j];
      const sunindextype* end = p.sparse_a->innerIndexPtr() + p.sparse_a->outerIndexPtr()[j + 1];
      p.sparse_diagonal.push_back(std::lower_bound(begin, end, j) - p.sparse_a->innerIndexPtr());
    }
  }
}

Eigen::Index Simulator::Impl::NumOutputIntervals() const {
  const SimulationOptions& options = problem.options;
  // The 1e-9 absorbs the rounding of (t_final - t_start) / output_step near an integer.
  return static_cast<Eigen::Index>(
      std::floor((options.t_final - options.t_start) / options.output_step + 1e-9));
}

SolverStatistics Simulator::Impl::Run(const Eigen::VectorXd& x0, const InputFunction& input,
                                      OutputSink& sink) {
  const StateSpace& system = problem.system;
  const SimulationOptions& options = problem.options;
  ThrowIfInvalid(x0.size() == system.num_states(),
                 "x0 has " + Str(x0.size()) + " entries, the system " +
                     Str(system.num_states()) + " states");
  std::vector<EventClock> clocks;
  for (const PeriodicEvent& event : events) {
    const double first = std::ceil((options.t_start - event.offset_s) / event.period_s - 1e-9);
    clocks.push_back({&event, std::max(0LL, static_cast<long long>(first))});
  }
  const auto next_event_instant = [&] {
    double t = std::numeric_limits<double>::infinity();
    for (const EventClock& clock : clocks) t = std::min(t, clock.Instant());
    return t;
  };
  // Applies every event due at t (in the order they were added); true if any was.
  const auto apply_events = [&](double t, Eigen::VectorXd& x) {
    bool any = false;
    for (EventClock& clock : clocks) {
      if (std::abs(clock.Instant() - t) > time_tolerance) continue;
      clock.event->update(t, x);
      ++clock.k;
      any = true;
    }
    return any;
  };

  Eigen::VectorXd x = x0;
  apply_events(options.t_start, x);
  Integration integration(problem, input, options.t_start, x);
  const auto emit = [&](double t) {
    const Eigen::VectorXd state = integration.StateMap();
    const Eigen::VectorXd u = integration.Input(t);
    sink.Append(t, state, system.C * state + system.D * u);
  };
  emit(options.t_start);

  const Eigen::Index last_output = NumOutputIntervals();
  Eigen::Index j = 1;
  for (;;) {
    const double t_event = next_event_instant();
    const bool at_final = t_event >= options.t_final - time_tolerance;
    const double t_stop = at_final ? options.t_final : t_event;
    integration.SetStopTime(t_stop);
    for (; j <= last_output && OutputInstant(j) < t_stop - time_tolerance; ++j) {
      integration.AdvanceTo(OutputInstant(j));
      emit(OutputInstant(j));
    }
    integration.AdvanceTo(t_stop);
    x = integration.StateMap();
    if (apply_events(t_stop, x)) {
      if (at_final) {
        integration.StateMap() = x;
      } else {
        integration.Restart(t_stop, x);
      }
    }
    if (j <= last_output && OutputInstant(j) <= t_stop + time_tolerance) {
      emit(OutputInstant(j));
      ++j;
    }
    if (at_final) break;
  }
  return integration.Statistics();
}

Simulator::Simulator(StateSpace system, SimulationOptions options)
    : impl_(std::make_unique<Impl>()) {
  system.CheckConsistent();
  ThrowIfInvalid(system.num_states() > 0, "the system has no states");
  ThrowIfInvalid(system.A.allFinite() && system.B.allFinite() && system.C.allFinite() &&
                     system.D.allFinite(),
                 "the system matrices contain non-finite entries");
  const SimulationOptions& o = options;
  ThrowIfInvalid(std::isfinite(o.t_start) && std::isfinite(o.t_final) && o.t_final > o.t_start,
                 "t_final must be > t_start; found t_start = " + Str(o.t_start) +
                     ", t_final = " + Str(o.t_final));
  ThrowIfInvalid(o.output_step > 0.0 && std::isfinite(o.output_step),
                 "output_step must be > 0; found " + Str(o.output_step));
  ThrowIfInvalid(o.rtol > 0.0 && o.atol >= 0.0,
                 "rtol must be > 0 and atol >= 0; found rtol = " + Str(o.rtol) +
                     ", atol = " + Str(o.atol));
  ThrowIfInvalid(o.max_steps > 0, "max_steps must be > 0; found " + Str(o.max_steps));
  impl_->problem.system = std::move(system);
  impl_->problem.options = options;
  impl_->time_tolerance =
      64.0 * std::numeric_limits<double>::epsilon() *
      std::max({std::abs(o.t_start), std::abs(o.t_final), o.output_step});
  impl_->ChooseLinearSolver();
}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

void Simulator::AddPeriodicEvent(PeriodicEvent event) {
  ThrowIfInvalid(event.period_s > 0.0 && std::isfinite(event.period_s),
                 "periodic event period_s must be > 0; found " + Str(event.period_s));
  ThrowIfInvalid(std::isfinite(event.offset_s) && event.offset_s >= 0.0,
                 "periodic event offset_s must be >= 0; found " + Str(event.offset_s));
  ThrowIfInvalid(static_cast<bool>(event.update), "periodic event has no update function");
  impl_->events.push_back(std::move(event));
}

const std::string& Simulator::linear_solver_description() const { return impl_->problem.description; }
LinearSolverKind Simulator::linear_solver() const { return impl_->problem.kind; }

SolverStatistics Simulator::Run(const Eigen::VectorXd& x0, const InputFunction& input,
                                OutputSink& sink) {
  return impl_->Run(x0, input, sink);
}

SolverStatistics SimulateLti(const StateSpace& system, const Eigen::VectorXd& x0,
                             const InputFunction& input, const SimulationOptions& options,
                             OutputSink& sink) {
  return Simulator(system, options).Run(x0, input, sink);
}

}  // namespace adam
