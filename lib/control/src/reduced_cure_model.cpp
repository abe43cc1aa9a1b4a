#include "curesim/control/reduced_cure_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "curesim/common/text.hpp"

namespace curesim::control {
namespace {

void CheckCells(const char* where, const char* what, Eigen::Index size, Eigen::Index cells) {
  if (size != cells) {
    throw std::invalid_argument(std::string(where) + ": " + what + " has " + std::to_string(size) +
                                " cells, the model " + std::to_string(cells));
  }
}

}  // namespace

ReducedCureModel::ReducedCureModel(TriangularSource source, double kappa, double control_period_s)
    : source_(std::move(source)), kappa_(kappa), control_period_s_(control_period_s) {
  if (!std::isfinite(kappa_)) {
    throw std::invalid_argument("ReducedCureModel: kappa must be finite");
  }
  if (!(control_period_s_ > 0.0) || !std::isfinite(control_period_s_)) {
    throw std::invalid_argument(
        "ReducedCureModel: control period = " + common::ShortestText(control_period_s_) +
        " s must be finite and > 0");
  }
}

Eigen::VectorXd ReducedCureModel::Step(const Eigen::VectorXd& monomer, const Eigen::VectorXd& gain,
                                       const SourceInput& input) const {
  CheckCells("ReducedCureModel::Step", "monomer", monomer.size(), source_.num_cells());
  const Eigen::VectorXd u = source_.Evaluate(gain, input);
  return (monomer.array() * (1.0 + kappa_ * control_period_s_ * u.array())).matrix();
}

LinearCureModel ReducedCureModel::Linearise(const Eigen::VectorXd& monomer,
                                            const Eigen::VectorXd& gain,
                                            const SourceInput& input_point) const {
  CheckCells("ReducedCureModel::Linearise", "monomer", monomer.size(), source_.num_cells());
  CheckCells("ReducedCureModel::Linearise", "gain", gain.size(), source_.num_cells());
  const Eigen::Index n = source_.num_cells();
  const double k_dt = kappa_ * control_period_s_;
  LinearCureModel model;
  model.input_point = input_point;
  model.footprint = source_.Footprint(input_point(kPosition));
  // Off the footprint u_j(U0) = 0 and the Jacobian's row is zero: A_j = 1 and B_j = 0.
  model.a = Eigen::VectorXd::Ones(n);
  model.b = Eigen::MatrixXd::Zero(n, 2);
  for (const Eigen::Index j : model.footprint) {
    const double u =
        input_point(kAmplitude) * (gain(j) * source_.ShapeOf(j, input_point(kPosition)));
    model.a(j) = 1.0 + k_dt * u;
    model.b.row(j) = (k_dt * monomer(j)) * source_.JacobianRowOf(j, gain(j), input_point);
  }
  return model;
}

}  // namespace curesim::control
