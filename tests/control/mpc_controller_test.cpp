// The MPC controller as a block: the safe input when a solve fails, non-finite estimates, the dose
// it integrates for itself, and that it acts on the estimate it is given (never on the plant).
#include "curesim/control/mpc_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "curesim/control/dose_tracker.hpp"
#include "curesim/plant/actuator_limits.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::control {
namespace {

config::Scenario MpcScenario(double setpoint = 0.5) {
  config::Scenario s;
  s.controller.type = config::ControllerType::kMpc;
  s.setpoint.cure = setpoint;
  return s;
}

signals::Estimate Truth(const plant::CuringPlant& plant, const plant::PlantState& state) {
  const Eigen::Index n = state.monomer.size();
  return {state.monomer, plant.absorption(), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
}

// A small closed loop (plant, perfect estimate, actuator limits) calling `on_step` after each
// controller step with the state it was given, its result and the plant's state at that time.
template <class OnStep>
plant::PlantState RunLoop(const config::Scenario& s, const MpcController& controller, int steps,
                          OnStep on_step) {
  const plant::CuringPlant plant(s);
  const plant::ActuatorLimits limits(s);
  plant::PlantState state = plant.Initial();
  MpcState cs = controller.Initial();
  signals::ActuatorInput applied;
  for (int k = 0; k < steps; ++k) {
    const signals::Estimate estimate = Truth(plant, state);
    const signals::ControlContext context{k * s.time.control_dt, state.source_position_m, applied};
    const MpcStep step = controller.Compute(cs, estimate, context);
    on_step(cs, estimate, context, step, state);
    const signals::ActuatorInput command =
        limits.Saturate(step.input, applied, state.source_position_m, state.path);
    if (limits.Finished(command, state.source_position_m, state.path)) break;
    for (int i = 0; i < 5; ++i) state = plant.Step(state, command, s.time.plant_dt);
    applied = command;
    cs = step.state;
  }
  return state;
}

TEST(Mpc, HoldsSafeInputWhenSolverFails) {
  // A realistic trigger: a hard cap of one iteration per step. It caps both methods of SolveQp, so
  // the active set only certifies a warm start whose own active set is optimal, and otherwise
  // SLSQP, its fallback, stops after one evaluation at its cap (kMaxIterations): a genuinely
  // failed solve.
  config::Scenario s = MpcScenario();
  s.controller.mpc.solver.max_iterations = 1;
  // A weak pull to the plan's speed, so that one iteration rarely suffices: the default (0.1)
  // makes the warm start (the plan) optimal on most steps, and the fallback would not be exercised.
  s.controller.mpc.position_increment_weight = 1.0e-3;
  const MpcController controller(s);
  int fallbacks = 0, steps = 0;
  const plant::PlantState end = RunLoop(
      s, controller, 300,
      [&](const MpcState& cs, const signals::Estimate& estimate,
          const signals::ControlContext& context, const MpcStep& step, const plant::PlantState&) {
        ++steps;
        if (!step.report.fallback) {
          // Solved, or (in the start dwell and at x_end, where the guards set the input) not run.
          if (step.report.status == signals::SolveReport::kNotRun) {
            EXPECT_EQ(step.report.method, signals::SolveReport::Method::kNone);
          } else {
            EXPECT_EQ(step.report.status, signals::SolveReport::kSolved);
          }
          return;
        }
        ++fallbacks;
        EXPECT_EQ(step.report.status, signals::SolveReport::kMaxIterations);  // recorded
        EXPECT_EQ(step.report.method, signals::SolveReport::Method::kSlsqp);
        EXPECT_EQ(step.report.iterations, 1);
        // The safe input is the plan's own first move, guards applied.
        const signals::ActuatorInput safe =
            controller.PlannedInput(controller.Prepare(cs, estimate, context));
        EXPECT_EQ(step.input.power_w, safe.power_w);
        EXPECT_EQ(step.input.velocity_mps, safe.velocity_mps);
        EXPECT_TRUE(std::isfinite(step.report.cost));
      });
  EXPECT_GT(fallbacks, 10) << "of " << steps;
  EXPECT_NEAR(end.source_position_m, s.actuator.x_end, 1e-9) << "the scan goes on";
}

TEST(Mpc, TheActiveSetSolvesEveryStepOfAScanWhereTheGuardsLeaveTheInputToTheQp) {
  // At x_start (the source at rest, dx = 0 on the box and on the cumulative input rows, a
  // degenerate vertex) and on some steps mid-scan the active set's steps are short; a row dependent
  // on the working set must not join it there (SLSQP, ten times slower, took those steps). In the
  // start dwell and at x_end the guards set the input: no QP is solved (status 0, not run).
  for (const double setpoint : {0.5, 0.8}) {
    const config::Scenario s = MpcScenario(setpoint);
    const MpcController controller(s);
    int steps = 0, not_run = 0;
    const plant::PlantState end = RunLoop(
        s, controller, 400,
        [&](const MpcState&, const signals::Estimate&, const signals::ControlContext& context,
            const MpcStep& step, const plant::PlantState&) {
          ++steps;
          if (step.report.status == signals::SolveReport::kNotRun) {
            ++not_run;
            EXPECT_EQ(step.report.method, signals::SolveReport::Method::kNone);
            EXPECT_FALSE(step.report.fallback);
            const bool at_start = context.source_position_m <= s.actuator.x_start + 1e-9;
            const bool at_end = context.source_position_m >= s.actuator.x_end - 0.01;
            EXPECT_TRUE(at_start || at_end) << "set point " << setpoint << ", step " << steps;
            return;
          }
          EXPECT_EQ(step.report.method, signals::SolveReport::Method::kActiveSet)
              << "set point " << setpoint << ", step " << steps;
        });
    EXPECT_NEAR(end.source_position_m, s.actuator.x_end, 1e-9);
    EXPECT_GT(not_run, 0);
    EXPECT_LT(not_run, steps / 3);
  }
}

TEST(Mpc, RejectsAControlHorizonLongerThanThePredictionNamingBoth) {
  config::Scenario s = MpcScenario();
  s.controller.horizon.prediction = 6;
  s.controller.horizon.control = 8;
  try {
    const MpcController controller(s);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(
        e.what(),
        "mpc: controller.horizon.control = 8 must be <= controller.horizon.prediction = 6");
  }
}

TEST(Mpc, HoldsThePreviousInputOnANonFiniteEstimate) {
  const config::Scenario s = MpcScenario();
  const MpcController controller(s);
  signals::Estimate estimate{Eigen::VectorXd::Ones(140), Eigen::VectorXd::Ones(140), {}, {}};
  estimate.monomer(70) = std::nan("");
  const MpcStep step = controller.Compute(controller.Initial(), estimate, {1.0, 0.6, {150.0, 0.2}});
  EXPECT_TRUE(step.report.fallback);
  EXPECT_EQ(step.report.status, signals::SolveReport::kInvalidEstimate);
  EXPECT_EQ(step.report.method, signals::SolveReport::Method::kNone);
  EXPECT_EQ(step.input.power_w, 150.0);
  EXPECT_EQ(step.input.velocity_mps, 0.2);
}

TEST(Mpc, IntegratesTheDoseOfTheAppliedInputsLikeThePlant) {
  // With the true absorption the controller's own dose record equals the plant's, step by step.
  const config::Scenario s = MpcScenario();
  const MpcController controller(s);
  double worst = 0.0, largest = 0.0;
  RunLoop(s, controller, 80,
          [&](const MpcState&, const signals::Estimate&, const signals::ControlContext&,
              const MpcStep& step, const plant::PlantState& plant_state) {
            worst = std::max(worst, (step.state.dose - plant_state.dose).cwiseAbs().maxCoeff());
            largest = std::max(largest, plant_state.dose.maxCoeff());
          });
  ASSERT_GT(largest, 0.0);
  EXPECT_LE(worst, 1e-12 * largest);
}

// The dose record's interval on both paths: the sum over the substeps' mid points, the cells in
// order within each, of eta_j I h / E_ph, exactly.
TEST(Mpc, DoseTrackerPathsAreTheSumOverTheMidPointsExactly) {
  const config::Scenario s = MpcScenario();
  const DoseTracker tracker(s);
  const Eigen::VectorXd x = plant::CellCentres(s.target.length, s.target.cells);
  const Eigen::Index n = x.size();
  Eigen::VectorXd absorption(n);
  Eigen::VectorXd start(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    absorption(j) = 0.6 + 0.8 * std::sin(0.37 * static_cast<double>(j)) * 0.5;
    start(j) = 1e-3 * std::cos(0.11 * static_cast<double>(j));
  }
  const signals::ActuatorInput applied{230.0, 0.17};
  const double position_now = 0.61;
  const int substeps = static_cast<int>(config::PlantSubsteps(s));
  const double h = s.time.control_dt / substeps;
  const double begin = position_now - applied.velocity_mps * s.time.control_dt;
  const plant::LambertianSource source(applied.power_w, s.source.distance);
  const double per_irradiance = h / plant::PhotonEnergyPerMole(s.source.wavelength);
  Eigen::VectorXd expected = start;
  for (int i = 0; i < substeps; ++i) {
    const double mid = begin + applied.velocity_mps * (i + 0.5) * h;
    for (Eigen::Index j = 0; j < n; ++j) {
      expected(j) +=
          absorption(j) * source.Irradiance((x(j) - mid) * (x(j) - mid)) * per_irradiance;
    }
  }
  for (const common::SimdPath path : {common::SimdPath::kSse2, common::SimdPath::kAvx2}) {
    if (path == common::SimdPath::kAvx2 && !common::HasAvx2()) continue;
    Eigen::VectorXd dose = start;
    tracker.Add(path, dose, applied, position_now, absorption);
    EXPECT_TRUE((dose.array() == expected.array()).all())
        << "AVX2 " << (path == common::SimdPath::kAvx2);
  }
}

TEST(Mpc, ActsOnTheEstimateNotThePlant) {
  // Mid-scan, an estimate that says "already at the set point everywhere" leaves nothing to do:
  // the lamp goes off and the source moves on at full speed.
  const config::Scenario s = MpcScenario(0.5);
  const MpcController controller(s);
  const MpcState cs = controller.Initial();
  const signals::Estimate cured{
      Eigen::VectorXd::Constant(140, 0.5), Eigen::VectorXd::Ones(140), {}, {}};
  const MpcStep step = controller.Compute(cs, cured, {3.0, 0.7, {60.0, 0.2}});
  EXPECT_FALSE(step.report.fallback);
  EXPECT_EQ(step.input.power_w, 0.0);
  EXPECT_EQ(step.input.velocity_mps, s.actuator.velocity_max);
  // And a fresh estimate at the same place asks for power.
  const signals::Estimate fresh{Eigen::VectorXd::Ones(140), Eigen::VectorXd::Ones(140), {}, {}};
  EXPECT_GT(controller.Compute(cs, fresh, {3.0, 0.7, {60.0, 0.2}}).input.power_w, 60.0);
}

TEST(Mpc, FirstStepRampsThePowerAtRest) {
  const config::Scenario s = MpcScenario(0.5);
  const MpcController controller(s);
  const signals::Estimate fresh{Eigen::VectorXd::Ones(140), Eigen::VectorXd::Ones(140), {}, {}};
  const MpcStep step = controller.Compute(controller.Initial(), fresh, {0.0, 0.2, {}});
  EXPECT_NEAR(step.input.power_w, 0.2 * 300.0, 1e-9);  // the slew allows 20 % per step
  EXPECT_EQ(step.input.velocity_mps, 0.0);
}

TEST(Mpc, PaperFormulationIsAvailable) {
  config::Scenario s = MpcScenario(0.5);
  s.controller.mpc.formulation = config::MpcFormulation::kPaper;
  const MpcController controller(s);
  const signals::Estimate fresh{Eigen::VectorXd::Ones(140), Eigen::VectorXd::Ones(140), {}, {}};
  const MpcStep step = controller.Compute(controller.Initial(), fresh, {0.0, 0.2, {}});
  EXPECT_FALSE(step.report.fallback);
  EXPECT_GT(step.input.power_w, 0.0);  // the footprint is far from its set point
}

}  // namespace
}  // namespace curesim::control
