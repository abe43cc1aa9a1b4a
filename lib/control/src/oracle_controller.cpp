// The oracle: plan on the truth at the first step, then play the schedule (see the header).
#include "curesim/control/oracle_controller.hpp"

namespace curesim::control {
namespace {

signals::SolveReport::Status ReportStatus(OracleStatus status) {
  switch (status) {
    case OracleStatus::kConverged:
      return signals::SolveReport::kSolved;
    case OracleStatus::kMaxEvaluations:
      return signals::SolveReport::kMaxIterations;
    case OracleStatus::kRoundoffLimited:
    case OracleStatus::kFailed:
      return signals::SolveReport::kFailed;
  }
  return signals::SolveReport::kFailed;
}

}  // namespace

OracleController::OracleController(const config::Scenario& truth) : truth_(truth) {}

ControlStep<OracleState> OracleController::Compute(const OracleState& state,
                                                   const signals::Estimate&,
                                                   const signals::ControlContext& context) const {
  ControlStep<OracleState> out;
  out.state.plan = state.plan;
  out.state.step = state.step + 1;
  if (!out.state.plan) {
    auto plan = std::make_shared<const OraclePlan>(PlanOracleSchedule(truth_));
    out.report.status = ReportStatus(plan->status);
    out.report.method = signals::SolveReport::Method::kSlsqp;
    out.report.iterations = plan->evaluations;
    out.report.cost = plan->cost;
    out.state.plan = std::move(plan);
  }
  out.input = ScheduleCommand(out.state.plan->schedule, state.step, context.source_position_m,
                              truth_.actuator.x_end, truth_.actuator.velocity_max);
  return out;
}

}  // namespace curesim::control
