#pragma once
// The non-negative quadratic programme of the whole-scan plan (docs/mpc.md section 8):
//
//   minimise 0.5 v' H v - f' v   subject to   v >= 0,
//
// H symmetric positive definite (n x n, small: the plan has ~50 variables; exactly symmetric, as
// the solver reads either triangle). With H = G' W G + S and f = G' W N this is non-negative least
// squares, min |W^(1/2) (G v - N)|^2 + v' S v.
//
// Solved exactly by the primal active-set method of Lawson and Hanson, on H directly: the free set
// P is grown by the variable with the most negative gradient; the QP restricted to P is solved by
// Cholesky, H_PP = L L', with L kept in the order the variables joined P and updated as they join
// (a bordered row) or leave (Givens rotations), O(|P|^2) per change; if the solve leaves P's
// feasible region the step is cut at the first bound reached and the variables at zero leave P. It
// stops when the gradient on the variables at zero is non-negative (to `tolerance` times the
// largest |f_i|), which with v_P optimal on P are the KKT conditions, so v is the exact minimiser.
// A warm start (the previous plan) seeds P with its positive entries: in a receding plan the active
// set rarely changes, so one factorisation is the usual cost. If H_PP is not safely positive
// definite (a new pivot not above 1e-14 H_jj) the solve stops, not converged.

#include <Eigen/Dense>

namespace curesim::control {

struct NonNegativeQpSolution {
  Eigen::VectorXd v;
  int iterations = 0;      // outer (active-set) iterations
  bool converged = false;  // KKT conditions met within the iteration cap
};

// `warm_start` of another size is ignored (cold start from v = 0); negative or non-finite entries
// count as 0. Throws std::invalid_argument if H is not n x n with n = f.size().
NonNegativeQpSolution SolveNonNegativeQp(const Eigen::MatrixXd& hessian,
                                         const Eigen::VectorXd& linear,
                                         const Eigen::VectorXd& warm_start,
                                         double tolerance = 1e-12, int max_iterations = 0);

}  // namespace curesim::control
