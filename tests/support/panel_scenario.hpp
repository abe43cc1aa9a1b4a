#pragma once
// A small panel for tests: its extent and grid, the scan's range along x, and the passes.

#include "curesim/config/scenario.hpp"

namespace curesim::testing {

struct PanelShape {
  double length_m;
  int cells;
  double width_m;
  int cells_across;
  double x_start_m;
  double x_end_m;
  double first_pass_m;
  double pass_spacing_m;
  int passes;
};

// The default scenario on a panel of `shape`.
inline config::Scenario PanelScenario(const PanelShape& shape) {
  config::Scenario s;
  s.target.length = shape.length_m;
  s.target.cells = shape.cells;
  s.target.width = shape.width_m;
  s.target.cells_across = shape.cells_across;
  s.actuator.x_start = shape.x_start_m;
  s.actuator.x_end = shape.x_end_m;
  s.actuator.path.first = shape.first_pass_m;
  s.actuator.path.spacing = shape.pass_spacing_m;
  s.actuator.path.count = shape.passes;
  return s;
}

// 0.4 x 0.3 m of 1 cm cells, three passes 0.1 m apart along x 0.05-0.35 m.
inline constexpr PanelShape kThreePassPanel{0.4, 40, 0.3, 30, 0.05, 0.35, 0.05, 0.1, 3};

}  // namespace curesim::testing
