// A real `curesim run` with an open-loop schedule: the file has the whole layout, and the recorded
// power and position follow the schedule through the actuator limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "support/command.hpp"
#include "support/hdf5_reader.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;

constexpr const char* kScheduledScan = R"(name: scheduled
time: {t_end: 8.0}
controller:
  type: open_loop
  schedule:
    t:        [0.0, 1.0, 3.0, 8.0]
    velocity: [0.0, 0.1, 0.2, 0.2]
    power:    [0.0, 300.0, 150.0, 150.0]
)";

// Schedule value at t, linear between the knots above.
double Knot(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (at >= t.back()) return v.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
  const double s = (at - t[hi - 1]) / (t[hi] - t[hi - 1]);
  return v[hi - 1] + s * (v[hi] - v[hi - 1]);
}

TEST(RunOutput, FileHasTheLayoutAndFollowsTheSchedule) {
  const fs::path dir = testing::FreshDirectory("run-output");
  testing::WriteFile(dir / "scheduled.yaml", kScheduledScan);
  const fs::path out = dir / "scheduled.h5";
  const auto r = testing::RunCuresim(
      "run '" + (dir / "scheduled.yaml").string() + "' -o '" + out.string() + "' --quiet", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const support::H5Reader file(out.string());
  for (const char* path :
       {"/x", "/time", "/plant/cure", "/plant/temperature", "/plant/absorption",
        "/sensor/temperature", "/estimate/cure", "/estimate/absorption", "/actuator/position",
        "/actuator/velocity", "/actuator/power", "/controller/solve_time", "/input/scenario"}) {
    ASSERT_TRUE(file.Exists(path)) << path;
    EXPECT_NO_THROW(file.ReadStringAttribute(path, "units")) << path;
  }
  EXPECT_EQ(file.ReadStringAttribute("/", "status"), "complete");

  const auto time = file.ReadDoubles("/time").values;
  const auto power = file.ReadDoubles("/actuator/power").values;
  const auto velocity = file.ReadDoubles("/actuator/velocity").values;
  const auto position = file.ReadDoubles("/actuator/position").values;
  const auto cure = file.ReadDoubles("/plant/cure");
  ASSERT_EQ(cure.shape, (std::vector<hsize_t>{time.size(), 140}));

  const std::vector<double> t{0.0, 1.0, 3.0, 8.0}, v{0.0, 0.1, 0.2, 0.2}, p{0.0, 300.0, 150.0, 150.0};
  const double dt = 0.05;
  double expected_position = 0.2;
  for (std::size_t k = 0; k + 1 < time.size(); ++k) {
    EXPECT_NEAR(time[k], k * dt, 1e-12);
    EXPECT_NEAR(position[k], expected_position, 1e-9) << "t = " << time[k];
    if (position[k] < 1.2 - 1e-9) {
      // The schedule's power ramps (300 W over 1 s, -150 W over 2 s) stay within the 60 W per
      // step slew limit, so the recorded power is the schedule itself.
      EXPECT_NEAR(power[k], Knot(t, p, time[k]), 1e-9) << "t = " << time[k];
      EXPECT_NEAR(velocity[k], std::min(Knot(t, v, time[k]), (1.2 - position[k]) / dt), 1e-9)
          << "t = " << time[k];
    }
    expected_position += velocity[k] * dt;
  }
  // It arrived at x_end, then the power came down at the slew limit and the run ended.
  EXPECT_NEAR(position.back(), 1.2, 1e-9);
  EXPECT_EQ(power.back(), 0.0);
  EXPECT_LT(time.back(), 8.0);
}

}  // namespace
}  // namespace curesim
