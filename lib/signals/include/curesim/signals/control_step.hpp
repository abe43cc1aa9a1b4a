#pragma once
// What a controller is told at each control step besides the estimate, and the outcome of its
// solve: data, recorded per step, never an exception.

#include <cstdint>
#include <limits>

#include "curesim/signals/actuator_input.hpp"

namespace curesim::signals {

struct ControlContext {
  double time_s = 0.0;
  double source_position_m = 0.0;  // x_a
  ActuatorInput previous_input;  // as applied over the interval that just ended (after the limits)
  // At the end of the current pass of the raster path (plant/raster_path.hpp; x_end on a strip).
  bool at_pass_end = false;
  double source_position_y_m = 0.0;  // y_a
  int pass = 0;                      // the current pass, or the pass the current turn follows
  bool turning = false;              // moving across between two passes
};

struct SolveReport {
  // How the step's solve ended, recorded per step as /controller/status (int32). These integers
  // are the file's meaning: never renumber one, only add (the table is also in docs/mpc.md,
  // section 9). Unscoped so that the recorder stores the integer without a cast.
  //   0  not run           no solve at this step (a controller without one: open loop; the MPC
  //                        where its guards set the input: the start dwell, x_end, a panel's
  //                        turns)
  //   1  solved            the solver's result is applied
  //   2  max iterations    the solver's iteration cap was hit; the fallback input is applied
  //   3  infeasible        no feasible point was found; fallback
  //   4  invalid problem   the QP's data were non-finite or its bounds empty; no solver ran;
  //                        fallback
  //   5  failed            the solver stopped otherwise (round-off limited, out of memory);
  //                        fallback
  //   6  invalid estimate  the estimate was non-finite or of the wrong size; no QP was built and
  //                        the previous input is held
  enum Status : std::int32_t {
    kNotRun = 0,
    kSolved = 1,
    kMaxIterations = 2,
    kInfeasible = 3,
    kInvalidProblem = 4,
    kFailed = 5,
    kInvalidEstimate = 6,
  };
  // Which method gave the solution (not recorded in the run file).
  enum class Method : std::int32_t {
    kNone = 0,       // no solve, or no method ran
    kActiveSet = 1,  // the dense active set, certified
    kPolished = 2,   // the warm start's polish, certified
    kSlsqp = 3,      // NLopt's SLSQP (polished afterwards when possible)
  };

  Status status = kNotRun;
  Method method = Method::kNone;
  int iterations = 0;  // the solver's own count (SLSQP's objective evaluations for the MPC)
  double cost = std::numeric_limits<double>::quiet_NaN();
  bool fallback = false;  // the safe input was applied because the solve failed
};

}  // namespace curesim::signals
