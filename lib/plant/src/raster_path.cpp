// The raster path: passes, turns, arc length (see the header).
#include "curesim/plant/raster_path.hpp"

#include <algorithm>
#include <cmath>

#include "curesim/plant/physics.hpp"

namespace curesim::plant {

RasterPath::RasterPath(const config::Scenario& s)
    : pass_y_(config::PassPositions(s)),
      x_start_(s.actuator.x_start),
      x_end_(s.actuator.x_end),
      turn_speed_(s.actuator.path.turn_speed),
      turn_power_(s.actuator.path.turn_power) {}

double RasterPath::TurnDirection(int pass) const {
  return pass_y(pass + 1) >= pass_y(pass) ? 1.0 : -1.0;
}

double RasterPath::Length() const {
  double length = passes() * (x_end_ - x_start_);
  for (int p = 0; p + 1 < passes(); ++p) length += std::abs(pass_y(p + 1) - pass_y(p));
  return length;
}

PathProgress RasterPath::Start() const { return {pass_y(0), 0.0, 0, false}; }

double RasterPath::RemainingInSegment(double x_m, const PathProgress& at) const {
  if (at.turning) return std::max(0.0, TurnDirection(at.pass) * (pass_y(at.pass + 1) - at.y_m));
  return std::max(0.0, Direction(at.pass) * (PassEndX(at.pass) - x_m));
}

bool RasterPath::AtPassEnd(double x_m, const PathProgress& at) const {
  if (at.turning) return false;
  return Direction(at.pass) > 0.0 ? x_m >= x_end_ - kArrivalTolerance_m
                                  : x_m <= x_start_ + kArrivalTolerance_m;
}

bool RasterPath::TurnBegins(double x_m, const PathProgress& at, double power_w) const {
  return !OnLastPass(at) && AtPassEnd(x_m, at) && power_w <= turn_power_;
}

bool RasterPath::Finished(double x_m, const PathProgress& at, double power_w) const {
  return OnLastPass(at) && AtPassEnd(x_m, at) && power_w == 0.0;
}

void RasterPath::Advance(double& x_m, PathProgress& at, double speed_mps, double power_w,
                         double dt_s) const {
  const double travel = speed_mps * dt_s;
  at.arc_m += travel;
  if (!Turning(x_m, at, power_w)) {
    x_m += Direction(at.pass) * travel;
    return;
  }
  at.turning = true;
  const double next_y = pass_y(at.pass + 1);
  at.y_m += TurnDirection(at.pass) * travel;
  if (std::abs(next_y - at.y_m) <= kArrivalTolerance_m) {
    at.y_m = next_y;
    at.pass += 1;
    at.turning = false;
  }
}

PathPoint RasterPath::Midway(double x_m, const PathProgress& at, double speed_mps, double power_w,
                             double dt_s) const {
  const double half = 0.5 * speed_mps * dt_s;
  if (!Turning(x_m, at, power_w)) return {x_m + Direction(at.pass) * half, at.y_m};
  return {x_m, at.y_m + TurnDirection(at.pass) * half};
}

PathPoint RasterPath::At(double s_m) const {
  const double pass_length = x_end_ - x_start_;
  double left = std::clamp(s_m, 0.0, Length());
  for (int p = 0; p < passes(); ++p) {
    if (left <= pass_length || p + 1 == passes()) {
      const double along = std::min(left, pass_length);
      return {PassStartX(p) + Direction(p) * along, pass_y(p)};
    }
    left -= pass_length;
    const double turn = std::abs(pass_y(p + 1) - pass_y(p));
    if (left <= turn) return {PassEndX(p), pass_y(p) + TurnDirection(p) * left};
    left -= turn;
  }
  return {PassEndX(passes() - 1), pass_y(passes() - 1)};
}

}  // namespace curesim::plant
