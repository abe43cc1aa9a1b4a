// The oracle's schedule model and optimisation (docs/oracle.md): the adjoint gradient against
// central differences, per control step and per node; the interpolation and its transpose; the
// model's final cure against the run's plant to round-off; every actuator limit on the schedule
// the run applies; and a deviation no worse than the open-loop scan and much better than the
// constant scan it starts from. On a short panel, so that the optimisations take a fraction of a
// second.
#include "curesim/control/oracle_schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "curesim/control/schedule_cure_model.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "support/numdiff.hpp"

namespace curesim::control {
namespace {

// 0.6 m panel of 60 cells, scan 0.1-0.4 m, an uneven absorption, no camera noise.
config::Scenario ShortPanel(config::ControllerType type) {
  config::Scenario s;
  s.target.length = 0.6;
  s.target.cells = 60;
  s.target.absorption = {{0.0, 0.2, 0.22, 0.3, 0.32, 0.6}, {1.0, 1.0, 0.7, 0.7, 1.0, 1.0}};
  s.actuator.x_start = 0.1;
  s.actuator.x_end = 0.4;
  s.time.t_end = 4.0;
  s.setpoint.cure = 0.6;
  s.sensor.noise_std = 0.0;
  s.estimator.type = config::EstimatorType::kPerfect;
  s.controller.type = type;
  config::ModelFromTruth(s);
  return s;
}

// A schedule strictly within the limits that does not reach x_end (no clamp active): 40 steps,
// power ramping up to about 200 W, wandering and down to 30 W at the end (off at the next step
// without a ramp), speed 0.05-0.1 m/s.
ScanSchedule WanderingSchedule() {
  ScanSchedule s;
  const int k = 40;
  s.power_w.resize(k);
  s.velocity_mps.resize(k);
  for (int i = 0; i < k; ++i) {
    s.power_w[i] = std::min({50.0 * (i + 1), 200.0 + 40.0 * std::sin(0.3 * i), 30.0 * (k - i)});
    s.velocity_mps[i] = 0.075 + 0.025 * std::cos(0.2 * i);
  }
  return s;
}

TEST(ScheduleCureModel, AdjointGradientEqualsCentralDifferences) {
  for (const bool bleaching : {true, false}) {
    config::Scenario s = ShortPanel(config::ControllerType::kOracle);
    s.material.bleaching = bleaching;
    const ScheduleCureModel model(s);
    const ScanSchedule schedule = WanderingSchedule();
    ScanSchedule gradient;
    const double j = model.Deviation(schedule, &gradient);
    ASSERT_GT(j, 1e-4);  // far from the set point: every step matters
    const auto k = schedule.steps();

    Eigen::VectorXd x(2 * k);
    x << schedule.power_w, schedule.velocity_mps;
    const auto cost = [&](const Eigen::VectorXd& z) {
      return model.Deviation({z.head(k), z.tail(k)}, nullptr);
    };
    Eigen::VectorXd step(2 * k);
    step << Eigen::VectorXd::Constant(k, 1e-3), Eigen::VectorXd::Constant(k, 1e-6);
    const Eigen::VectorXd numeric = testing::CentralDifferenceGradient(cost, x, step);
    Eigen::VectorXd adjoint(2 * k);
    adjoint << gradient.power_w, gradient.velocity_mps;
    const double scale = numeric.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    for (Eigen::Index i = 0; i < 2 * k; ++i) {
      EXPECT_NEAR(adjoint[i], numeric[i], 1e-6 * scale)
          << (i < k ? "power" : "velocity") << " of step " << i % k << ", bleaching " << bleaching;
    }
  }
}

TEST(ScheduleNodes, GatherIsTheTransposeOfInterpolate) {
  for (const auto& [steps, spacing] :
       {std::pair{41, 4}, std::pair{40, 4}, std::pair{7, 3}, std::pair{5, 1}, std::pair{1, 4}}) {
    const ScheduleNodes nodes(steps, spacing);
    EXPECT_EQ(nodes.node_steps().front(), 0);
    EXPECT_EQ(nodes.node_steps().back(), steps - 1);
    const Eigen::VectorXd a = Eigen::VectorXd::LinSpaced(nodes.size(), 0.3, 1.7).array().sin();
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(steps, -1.0, 2.0).array().cos();
    EXPECT_NEAR(nodes.Interpolate(a).dot(b), a.dot(nodes.Gather(b)), 1e-12)
        << steps << " steps, spacing " << spacing;
    // At a node the interpolation is the node's value.
    const Eigen::VectorXd at = nodes.Interpolate(a);
    for (Eigen::Index i = 0; i < nodes.size(); ++i) {
      EXPECT_EQ(at[nodes.node_steps()[static_cast<std::size_t>(i)]], a[i]);
    }
  }
}

TEST(OracleProblem, NodeGradientEqualsCentralDifferences) {
  const config::Scenario s = ShortPanel(config::ControllerType::kOracle);
  const ScheduleCureModel model(s);
  const OracleProblem problem(model, s.controller.oracle, 45);
  // A point inside the bounds: the start, perturbed.
  Eigen::VectorXd z = problem.Start();
  const Eigen::Index n = problem.nodes().size();
  for (Eigen::Index i = 0; i < n; ++i) {
    z[i] = std::min(0.9 * problem.upper()[i], z[i] * (1.0 + 0.2 * std::sin(1.3 * i)));
    z[n + i] *= 0.8 + 0.1 * std::cos(0.7 * i);
  }
  ASSERT_TRUE((z.array() > problem.lower().array()).all());
  ASSERT_TRUE((z.array() < problem.upper().array()).all());
  Eigen::VectorXd gradient;
  problem.Cost(z, &gradient);
  const Eigen::VectorXd numeric = testing::CentralDifferenceGradient(
      [&](const Eigen::VectorXd& y) { return problem.Cost(y, nullptr); }, z,
      Eigen::VectorXd::Constant(z.size(), 1e-6));
  const double scale = numeric.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    EXPECT_NEAR(gradient[i], numeric[i], 1e-6 * scale) << "variable " << i;
  }
}

TEST(OracleProblem, StartMeetsEveryConstraint) {
  const config::Scenario s = ShortPanel(config::ControllerType::kOracle);
  const ScheduleCureModel model(s);
  for (const std::int64_t k : {30, 31, 45, 80}) {
    const OracleProblem problem(model, s.controller.oracle, k);
    const Eigen::VectorXd z = problem.Start();
    EXPECT_TRUE((z.array() >= problem.lower().array()).all()) << k;
    EXPECT_TRUE((z.array() <= problem.upper().array()).all()) << k;
    EXPECT_LE((problem.slew_rows() * z - problem.slew_bounds()).maxCoeff(), 1e-12) << k;
    EXPECT_NEAR(problem.travel_row().dot(z), problem.travel(), 1e-12) << k;
  }
}

TEST(OracleSchedule, PredictedFinalCureIsTheRunsToRoundOff) {
  const config::Scenario s = ShortPanel(config::ControllerType::kOracle);
  const OraclePlan plan = PlanOracleSchedule(s);
  const PlayedScan predicted = ScheduleCureModel(s).Play(plan.schedule);
  const runner::ScenarioRun run = runner::RunScenario(s);
  ASSERT_EQ(run.Status(), "complete");
  const loop::RunHistory& h = run.history;
  ASSERT_EQ(static_cast<std::int64_t>(h.steps()), predicted.end_step + 1);
  const std::size_t n = h.cells(), last = (h.steps() - 1) * n;
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_NEAR(h.plant_cure[last + j], predicted.cure[static_cast<Eigen::Index>(j)], 1e-12)
        << "cell " << j;
  }
  EXPECT_NEAR(run.metrics.cure_rms_deviation, std::sqrt(plan.deviation), 1e-12);
  EXPECT_NEAR(run.metrics.energy_j, predicted.energy_j, 1e-9 * predicted.energy_j);
  // The report of step 0 is the optimisation's; later steps solve nothing.
  EXPECT_EQ(h.solver_status.front(), signals::SolveReport::kSolved) << ToString(plan.status);
  EXPECT_EQ(h.solver_iterations.front(), plan.evaluations);
  for (std::size_t k = 1; k < h.steps(); ++k) {
    EXPECT_EQ(h.solver_status[k], signals::SolveReport::kNotRun);
  }
  // The same scenario again: the same run, bit for bit.
  const runner::ScenarioRun again = runner::RunScenario(s);
  EXPECT_EQ(again.history.plant_cure, h.plant_cure);
  EXPECT_EQ(again.history.power, h.power);
  EXPECT_EQ(again.history.velocity, h.velocity);
}

TEST(OracleSchedule, RespectsEveryActuatorLimit) {
  const config::Scenario s = ShortPanel(config::ControllerType::kOracle);
  const OraclePlan plan = PlanOracleSchedule(s);
  const double slew = s.actuator.power_slew_max * s.source.power_max;
  // The schedule itself, before the actuator's clamps (with the power off before and after).
  const ScanSchedule& p = plan.schedule;
  ASSERT_GT(p.steps(), 0);
  double previous = 0.0, travel = 0.0;
  for (std::int64_t k = 0; k < p.steps(); ++k) {
    EXPECT_GE(p.power_w[k], 0.0) << k;
    EXPECT_LE(p.power_w[k], s.source.power_max) << k;
    EXPECT_LE(std::abs(p.power_w[k] - previous), slew * (1.0 + 1e-9)) << k;
    EXPECT_GE(p.velocity_mps[k], s.actuator.velocity_min) << k;
    EXPECT_LE(p.velocity_mps[k], s.actuator.velocity_max) << k;
    previous = p.power_w[k];
    travel += p.velocity_mps[k] * s.time.control_dt;
  }
  EXPECT_LE(previous, slew * (1.0 + 1e-9));  // off at the finishing step
  EXPECT_NEAR(travel, s.actuator.x_end - s.actuator.x_start, 1e-9);

  // And the run: what it applied is the schedule, within the limits, ending at x_end, power off.
  const runner::ScenarioRun run = runner::RunScenario(s);
  ASSERT_EQ(run.Status(), "complete");
  const loop::RunHistory& h = run.history;
  ASSERT_EQ(static_cast<std::int64_t>(h.steps()), p.steps() + 1);
  for (std::size_t k = 0; k + 1 < h.steps(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    EXPECT_NEAR(h.power[k], p.power_w[i], 1e-9) << k;
    EXPECT_LE(h.position[k], s.actuator.x_end + 1e-9) << k;
    if (k > 0) {
      EXPECT_LE(std::abs(h.power[k] - h.power[k - 1]), slew * (1.0 + 1e-9)) << k;
    }
  }
  EXPECT_NEAR(h.position.back(), s.actuator.x_end, 1e-9);
  EXPECT_EQ(h.power.back(), 0.0);
  EXPECT_LE(run.metrics.process_time_s, s.time.t_end);
}

TEST(OracleSchedule, NoWorseThanTheOpenLoopAndFarBetterThanItsStart) {
  const config::Scenario s = ShortPanel(config::ControllerType::kOracle);
  const OraclePlan plan = PlanOracleSchedule(s);
  EXPECT_FALSE(plan.open_loop_kept);
  EXPECT_LE(plan.deviation, plan.open_loop_deviation);
  // The open loop as a run (the scenario's 0.2 m/s and 300 W): the oracle's RMS is below it.
  config::Scenario open = s;
  open.controller.type = config::ControllerType::kOpenLoop;
  const double open_rms = runner::RunScenario(open).metrics.cure_rms_deviation;
  EXPECT_NEAR(std::sqrt(plan.open_loop_deviation), open_rms, 1e-12);
  const runner::ScenarioRun oracle = runner::RunScenario(s);
  EXPECT_LT(oracle.metrics.cure_rms_deviation, open_rms);
  // The open-loop baseline is the constant scan: a schedule (not validated for the oracle, here
  // an inconsistent one) is not read.
  config::Scenario scheduled = s;
  scheduled.controller.schedule.t = {0.0, 1.0};
  EXPECT_EQ(PlanOracleSchedule(scheduled).open_loop_deviation, plan.open_loop_deviation);
  // The tuned constant scan the optimisation starts from at the chosen K: at least 5 times worse
  // in RMS (measured: 9.4 times).
  const ScheduleCureModel model(s);
  const OracleProblem problem(model, s.controller.oracle, plan.steps);
  const double start = problem.Cost(problem.Start(), nullptr);
  EXPECT_LT(std::sqrt(plan.deviation), 0.2 * std::sqrt(start));
}

}  // namespace
}  // namespace curesim::control
