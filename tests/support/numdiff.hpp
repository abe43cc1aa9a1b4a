#pragma once
// Central finite differences, the one numdiff helper of the tests: the gradient of a scalar
// function, component by component, (f(x + h_i e_i) - f(x - h_i e_i)) / (2 h_i).

#include <Eigen/Dense>

namespace curesim::testing {

template <class Function>
Eigen::VectorXd CentralDifferenceGradient(const Function& f, const Eigen::VectorXd& x,
                                          const Eigen::VectorXd& step) {
  Eigen::VectorXd g(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd plus = x, minus = x;
    plus[i] += step[i];
    minus[i] -= step[i];
    g[i] = (f(plus) - f(minus)) / (2.0 * step[i]);
  }
  return g;
}

}  // namespace curesim::testing
