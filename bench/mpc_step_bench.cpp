// Time of one MPC step at the defaults (N = 140, H_p = 8, H_u = 6), in two parts.
//
// Part 1, the numerical core: linearise the reduced model, condense the prediction, build the QP
// and solve it (active set, SLSQP as its fallback; or SLSQP alone). Prints the median, 99th
// percentile and maximum over the steps, per phase and in total, for several solver options.
//
// Part 2, the whole controller: MpcController::Compute (dose, plan fit and walk, reference, QP,
// guards) in closed loop with the plant and the perfect estimator, on the paper's three scenarios
// (uniform 0.5, uniform 0.8, uneven 0.6), each scan repeated `repeats` times; the plan (Prepare)
// is timed separately on the same inputs.
//
//   curesim_mpc_step_bench [steps=2000] [repeats=20]
//
// The problems come from a small closed loop on the reduced model itself (no plant, no estimator):
// the source starts mid-scan at 60 % amplitude with the cells behind it half cured (m ~ 0.5) and
// those ahead fresh (m = 1); the set point is m = 0.5 under the footprint (Q = 1 there, 0
// elsewhere), R = diag(1e-2, 1); the first move of each solution is applied and the reduced model
// stepped. The loop restarts from x_a = 0.3 .. 1.1 every 100 steps, so the sequence covers the
// panel. The same sequence of problems is replayed for every solver variant; "warm" variants start
// from the previous step's solution shifted by one step (ShiftIncrements), the others from z = 0.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "curesim/control/condensed_prediction.hpp"
#include "curesim/control/mpc_controller.hpp"
#include "curesim/control/mpc_qp.hpp"
#include "curesim/control/qp_solver.hpp"
#include "curesim/control/reduced_cure_model.hpp"
#include "curesim/plant/actuator_limits.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "percentile.hpp"

namespace {

namespace control = curesim::control;
using control::SourceInput;
using Clock = std::chrono::steady_clock;
using curesim::bench::Percentile;

constexpr int kCells = 140;
constexpr int kPredictionHorizon = 8;
constexpr int kControlHorizon = 6;
constexpr double kControlPeriod = 0.05;
constexpr double kDistance = 0.05;
constexpr int kRestartEvery = 100;

struct Problem {
  Eigen::VectorXd monomer;
  SourceInput previous;
};

struct Bench {
  Eigen::VectorXd x;
  control::ReducedCureModel model;
  Eigen::VectorXd gain;
  control::MpcQpSpec spec;
};

Bench MakeBench() {
  Eigen::VectorXd x(kCells);
  for (Eigen::Index j = 0; j < kCells; ++j) x(j) = (static_cast<double>(j) + 0.5) * 0.01;
  control::ReducedCureModel model(
      control::TriangularSource(x, control::AreaMatchedHalfWidth(kDistance)),
      -0.186 * std::sqrt(0.6 * 10.0 * 85.0), kControlPeriod);
  const double u_max = control::AmplitudeFromPower(300.0, kDistance, 327744.0);
  control::MpcQpSpec spec;
  spec.increment_weight = Eigen::Vector2d(1e-2, 1.0);
  spec.input_lower = SourceInput(0.0, 0.2);
  spec.input_upper = SourceInput(u_max, 1.2);
  spec.increment_lower = SourceInput(-0.2 * u_max, 0.0);
  spec.increment_upper = SourceInput(0.2 * u_max, 0.2 * kControlPeriod);
  return Bench{x, std::move(model), Eigen::VectorXd::Ones(kCells), spec};
}

struct StepResult {
  control::QpSolution solution;
  double linearise_us, condense_us, build_us, solve_us;
};

double Microseconds(Clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

StepResult Step(Bench& b, const Problem& p, const Eigen::VectorXd& warm_start,
                const control::QpSolverOptions& options) {
  const auto t0 = Clock::now();
  const control::LinearCureModel linear = b.model.Linearise(p.monomer, b.gain, p.previous);
  const auto t1 = Clock::now();
  const control::CondensedPrediction prediction =
      control::Condense(linear, p.monomer, p.previous, kPredictionHorizon, kControlHorizon);
  const auto t2 = Clock::now();
  const auto footprint = static_cast<Eigen::Index>(prediction.rows.size());
  b.spec.reference.setConstant(footprint, kPredictionHorizon, 0.5);
  b.spec.state_weight.setOnes(footprint, kPredictionHorizon);
  const control::QpProblem qp = control::BuildMpcQp(prediction, b.spec);
  const auto t3 = Clock::now();
  control::QpSolution solution = control::SolveQp(qp, warm_start, options);
  const auto t4 = Clock::now();
  return {std::move(solution), Microseconds(t1 - t0), Microseconds(t2 - t1), Microseconds(t3 - t2),
          Microseconds(t4 - t3)};
}

// The problem sequence of the small closed loop (default solver options, warm started).
std::vector<Problem> RecordProblems(Bench& b, int steps) {
  const double u_max = b.spec.input_upper(control::kAmplitude);
  std::vector<Problem> problems;
  Problem p;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(2 * kControlHorizon);
  for (int k = 0; k < steps; ++k) {
    if (k % kRestartEvery == 0) {
      const double start = 0.3 + 0.8 * static_cast<double>((k / kRestartEvery) % 9) / 8.0;
      p.previous = SourceInput(0.6 * u_max, start);
      p.monomer.resize(kCells);
      for (Eigen::Index j = 0; j < kCells; ++j) {
        p.monomer(j) = 0.75 + 0.25 * std::tanh((b.x(j) - start) / 0.05);
      }
      z.setZero();
    }
    problems.push_back(p);
    const StepResult r = Step(b, p, control::ShiftIncrements(z), control::QpSolverOptions{});
    z = r.solution.z;
    const SourceInput input = p.previous + z.head<2>();
    p.monomer = b.model.Step(p.monomer, b.gain, input);
    p.previous = input;
  }
  return problems;
}

void Replay(Bench& b, const std::vector<Problem>& problems, const char* name, bool warm,
            const control::QpSolverOptions& options) {
  std::vector<double> linearise, condense, build, solve, total, evaluations;
  int converged = 0, polished = 0, no_slsqp = 0;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(2 * kControlHorizon);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    if (k % kRestartEvery == 0) z.setZero();
    const Eigen::VectorXd start =
        warm ? control::ShiftIncrements(z) : Eigen::VectorXd::Zero(2 * kControlHorizon);
    const StepResult r = Step(b, problems[k], start, options);
    z = r.solution.z;
    linearise.push_back(r.linearise_us);
    condense.push_back(r.condense_us);
    build.push_back(r.build_us);
    solve.push_back(r.solve_us);
    total.push_back(r.linearise_us + r.condense_us + r.build_us + r.solve_us);
    evaluations.push_back(r.solution.iterations);
    converged += r.solution.converged ? 1 : 0;
    polished += r.solution.polished ? 1 : 0;
    no_slsqp += r.solution.iterations == 0 ? 1 : 0;
  }
  std::printf(
      "%s\n  %zu steps: converged %d, polished %d, SLSQP skipped %d, evaluations median %.0f"
      " p99 %.0f max %.0f\n",
      name, problems.size(), converged, polished, no_slsqp, Percentile(evaluations, 0.5),
      Percentile(evaluations, 0.99), *std::max_element(evaluations.begin(), evaluations.end()));
  auto row = [](const char* phase, const std::vector<double>& v) {
    std::printf("  %-10s median %7.1f us   p99 %7.1f us   max %7.1f us\n", phase,
                Percentile(v, 0.5), Percentile(v, 0.99), *std::max_element(v.begin(), v.end()));
  };
  row("linearise", linearise);
  row("condense", condense);
  row("build QP", build);
  row("solve", solve);
  row("total", total);
}

// Part 2: the whole controller step in closed loop.
struct ControllerTimes {
  std::vector<double> compute, prepare;
  int steps = 0, fallbacks = 0, runs = 0, complete = 0;
};

void TimeController(const curesim::config::Scenario& s, int repeats, ControllerTimes& t) {
  namespace plant = curesim::plant;
  namespace signals = curesim::signals;
  const control::MpcController controller(s);
  const plant::CuringPlant truth(s);
  const plant::ActuatorLimits limits(s);
  const int last = static_cast<int>(s.time.t_end / s.time.control_dt);
  const auto substeps = curesim::config::PlantSubsteps(s);
  for (int r = 0; r < repeats; ++r) {
    plant::PlantState state = truth.Initial();
    control::MpcState cs = controller.Initial();
    signals::ActuatorInput applied;
    ++t.runs;
    for (int k = 0; k <= last; ++k) {
      const signals::Estimate estimate{state.monomer, truth.absorption(), {}, {}};
      const signals::ControlContext context{k * s.time.control_dt, state.source_position_m,
                                            applied};
      const auto t0 = Clock::now();
      const control::MpcPreparation prep = controller.Prepare(cs, estimate, context);
      const auto t1 = Clock::now();
      const control::MpcStep step = controller.Compute(cs, estimate, context);
      const auto t2 = Clock::now();
      t.prepare.push_back(Microseconds(t1 - t0));
      t.compute.push_back(Microseconds(t2 - t1));
      ++t.steps;
      t.fallbacks += step.report.fallback ? 1 : 0;
      (void)prep;
      const signals::ActuatorInput command =
          limits.Saturate(step.input, applied, state.source_position_m, state.path);
      if (limits.Finished(command, state.source_position_m, state.path)) {
        ++t.complete;
        break;
      }
      for (int i = 0; i < substeps; ++i) state = truth.Step(state, command, s.time.plant_dt);
      applied = command;
      cs = step.state;
    }
  }
}

void ControllerBench(int repeats) {
  namespace config = curesim::config;
  auto scenario = [](double setpoint) {
    config::Scenario s;
    s.controller.type = config::ControllerType::kMpc;
    s.setpoint.cure = setpoint;
    return s;
  };
  config::Scenario uneven = scenario(0.6);
  uneven.target.absorption = {{0.0, 0.33, 0.35, 0.55, 0.57, 0.78, 0.8, 1.0, 1.02, 1.4},
                              {1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0}};
  const std::pair<const char*, config::Scenario> cases[] = {
      {"uniform, set point 0.5", scenario(0.5)},
      {"uniform, set point 0.8", scenario(0.8)},
      {"uneven, set point 0.6", uneven}};
  std::printf("\nMpcController::Compute in closed loop (plant, perfect estimator), %d scans each\n",
              repeats);
  ControllerTimes all;
  auto row = [](const char* name, const ControllerTimes& t) {
    std::printf("  %-24s %5d steps, %d/%d scans complete, fallbacks %d\n", name, t.steps,
                t.complete, t.runs, t.fallbacks);
    std::printf("    Compute   median %7.1f us   p99 %7.1f us   max %7.1f us\n",
                Percentile(t.compute, 0.5), Percentile(t.compute, 0.99),
                *std::max_element(t.compute.begin(), t.compute.end()));
    std::printf("    (plan)    median %7.1f us   p99 %7.1f us   max %7.1f us\n",
                Percentile(t.prepare, 0.5), Percentile(t.prepare, 0.99),
                *std::max_element(t.prepare.begin(), t.prepare.end()));
  };
  for (const auto& [name, s] : cases) {
    ControllerTimes t;
    TimeController(s, repeats, t);
    row(name, t);
    all.compute.insert(all.compute.end(), t.compute.begin(), t.compute.end());
    all.prepare.insert(all.prepare.end(), t.prepare.begin(), t.prepare.end());
    all.steps += t.steps;
    all.runs += t.runs;
    all.complete += t.complete;
    all.fallbacks += t.fallbacks;
  }
  row("all three", all);
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 2000;
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 20;
  Bench bench = MakeBench();
  const std::vector<Problem> problems = RecordProblems(bench, steps);

  struct Variant {
    const char* name;
    bool warm;
    control::QpScaling scaling;
    bool polish;
    bool active_set;
  };
  const Variant variants[] = {
      {"defaults (active set, Cholesky scaling, polish), warm start", true,
       control::QpScaling::kCholesky, true, true},
      {"SLSQP with polish, no active set (active_set = false), warm start", true,
       control::QpScaling::kCholesky, true, false},
      {"defaults (active set, Cholesky scaling, polish), cold start", false,
       control::QpScaling::kCholesky, true, true},
      {"SLSQP only (Cholesky scaling), warm start", true, control::QpScaling::kCholesky, false,
       false},
      {"diagonal scaling, polish, no active set, warm start", true, control::QpScaling::kDiagonal,
       true, false},
      {"SLSQP only, no scaling, cold start", false, control::QpScaling::kNone, false, false},
  };
  for (const Variant& v : variants) {
    control::QpSolverOptions options;
    options.scaling = v.scaling;
    options.polish = v.polish;
    options.active_set = v.active_set;
    Replay(bench, problems, v.name, v.warm, options);
  }
  ControllerBench(repeats);
  return 0;
}
