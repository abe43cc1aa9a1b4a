#pragma once
// The lamp's path over the panel (model.md section 2, extended to a surface): a raster
// (boustrophedon) of passes along x between x_start and x_end, pass p at y_p, the even passes
// forward (+x) and the odd ones back (-x), joined by turns: moves across, from y_p to y_(p+1) at
// x = the end of pass p, at the set turn speed with the lamp at the set turn power. One pass (the
// default, at the panel's centre line) is the scan of the 1-D model.
//
// Arc length s runs along the whole path: pass p covers L = x_end - x_start, turn p covers
// |y_(p+1) - y_p|. The controller's velocity is the speed ds/dt along a pass; a turn's speed is
// the path's.
//
// The source's position is integrated step by step, x_a += d_p v dt along pass p (d_p = +-1)
// and y_a += sign(y_(p+1) - y_p) v dt in a turn, exactly as the 1-D plant integrates x_a, so
// that one pass reproduces it bit for bit.
//
// A pass ends at its end (within kArrivalTolerance_m) once the lamp's power is at most the turn
// power: the lamp dwells there while the power ramps down, as at x_end in 1-D, then turns. The
// scan ends at the end of the last pass with the power off.

#include <vector>

#include "curesim/config/scenario.hpp"

namespace curesim::plant {

// Where along the path the source is, besides x_a (PlantState::source_position_m).
struct PathProgress {
  double y_m = 0.0;    // y_a
  double arc_m = 0.0;  // s, the arc length travelled
  int pass = 0;        // the current pass, or the pass the current turn follows
  bool turning = false;
};

// A point of the path.
struct PathPoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

class RasterPath {
 public:
  explicit RasterPath(const config::Scenario& scenario);

  int passes() const { return static_cast<int>(pass_y_.size()); }
  double pass_y(int pass) const { return pass_y_[static_cast<std::size_t>(pass)]; }
  // +1 for a pass along +x (the even ones), -1 back.
  double Direction(int pass) const { return pass % 2 == 0 ? 1.0 : -1.0; }
  double PassStartX(int pass) const { return pass % 2 == 0 ? x_start_ : x_end_; }
  double PassEndX(int pass) const { return pass % 2 == 0 ? x_end_ : x_start_; }
  double turn_speed() const { return turn_speed_; }
  double turn_power() const { return turn_power_; }
  // The whole path's arc length.
  double Length() const;

  // The source at rest at the start of the first pass: x_start, y_0.
  PathProgress Start() const;
  double StartX() const { return x_start_; }

  // The distance left to the end of the current pass, or of the current turn (>= 0).
  double RemainingInSegment(double x_m, const PathProgress& at) const;
  bool AtPassEnd(double x_m, const PathProgress& at) const;
  bool OnLastPass(const PathProgress& at) const { return at.pass + 1 >= passes(); }
  // At the end of a pass that is not the last, with the power down to the turn power.
  bool TurnBegins(double x_m, const PathProgress& at, double power_w) const;
  // The scan is done: at the end of the last pass, power off.
  bool Finished(double x_m, const PathProgress& at, double power_w) const;

  // The source after `dt_s` at `speed_mps` from (x_m, at), in a turn when `at.turning` or the
  // turn begins at `power_w`. A turn that arrives (within kArrivalTolerance_m) lands on the next
  // pass's y and starts it.
  void Advance(double& x_m, PathProgress& at, double speed_mps, double power_w, double dt_s) const;
  // The source's position half-way through such a step.
  PathPoint Midway(double x_m, const PathProgress& at, double speed_mps, double power_w,
                   double dt_s) const;

  // The point at arc length `s_m` along the path, clamped to [0, Length()].
  PathPoint At(double s_m) const;

 private:
  bool Turning(double x_m, const PathProgress& at, double power_w) const {
    return at.turning || TurnBegins(x_m, at, power_w);
  }
  // +1 when the turn after `pass` moves to larger y.
  double TurnDirection(int pass) const;

  std::vector<double> pass_y_;
  double x_start_;
  double x_end_;
  double turn_speed_;
  double turn_power_;
};

}  // namespace curesim::plant
