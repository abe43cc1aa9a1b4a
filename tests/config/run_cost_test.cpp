// The cost of a run, estimated from the scenario before it starts (EstimateRunCost), and the
// budgets ValidateScenario holds it to: counts that no integer type could hold are refused with
// the keys that make them, never truncated or overflowed.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "curesim/config/load.hpp"
#include "curesim/config/scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::LoadErrors;

TEST(RunCost, SubstepsPerPeriodRoundsAndIsAtLeastOne) {
  EXPECT_EQ(SubstepsPerPeriod(0.05, 0.01), 5);
  EXPECT_EQ(SubstepsPerPeriod(0.0499999, 0.01), 5);
  EXPECT_EQ(SubstepsPerPeriod(0.001, 0.01), 1);
  EXPECT_EQ(SubstepsPerPeriod(1.0, 1e-300), std::numeric_limits<std::int64_t>::max());
}

TEST(RunCost, DefaultsCountStepsSubstepsCellsAndHistoryBytes) {
  const RunCost cost = EstimateRunCost(Scenario{});
  // 12 s at 50 ms: steps 0..240, each a record; 5 plant steps of 10 ms per control step.
  EXPECT_EQ(LastControlStep(Scenario{}), 240);
  EXPECT_EQ(PlantSubsteps(Scenario{}), 5);
  EXPECT_EQ(cost.records, 241.0);
  EXPECT_EQ(cost.substeps, 5.0);
  EXPECT_EQ(cost.plant_cell_steps, 240.0 * 5.0 * 140.0);
  // Per record: 7 K x N double arrays and 8 doubles plus 2 ints of scalars.
  EXPECT_EQ(cost.history_bytes, 241.0 * (7.0 * 140.0 * 8.0 + 8.0 * 8.0 + 2.0 * 4.0));
}

TEST(RunCost, CountsBeyondAnyIntAreExactIn64Bits) {
  Scenario s;
  s.time.t_end = 1.0e9;  // 2e10 control steps: an int overflows
  EXPECT_EQ(LastControlStep(s), 20'000'000'000);
  s.time.t_end = 12.0;
  s.time.plant_dt = 1.0e-12;  // 5e10 substeps: an int truncates
  EXPECT_EQ(PlantSubsteps(s), 50'000'000'000);
  s.time.t_end = 1.0e300;  // beyond int64: saturates instead of undefined behaviour
  EXPECT_EQ(LastControlStep(s), std::numeric_limits<std::int64_t>::max());
  EXPECT_GT(EstimateRunCost(s).history_bytes, 1.0e300);
}

TEST(RunCost, ValidationRefusesAHistoryBeyondTheBudgetNamingTheKeys) {
  EXPECT_EQ(LoadErrors("", {{"time.t_end=1.0e9"}}),
            "--set time.t_end=1.0e9:1:12: time.t_end = 1e+09: the run's history would hold "
            "1.58e+14 bytes (2e+10 control steps of 140 cells; target.cells, time.control_dt), "
            "more than the budget of 4e+09 bytes; shorten time.t_end, use fewer target.cells or "
            "a longer time.control_dt");
  // A parked source never reaches x_end: the run lasts the whole t_end.
  const std::string parked =
      LoadErrors("time: {t_end: 1e7}\ncontroller: {type: open_loop, velocity: 0}\n");
  EXPECT_EQ(parked.rfind("s.yaml:1:15: time.t_end = 1e+07: the run's history would hold ", 0), 0u)
      << parked;
  // 100,000 cells (no conduction, so FTCS allows the plant step) over 100 s: 11 GB.
  const std::string fine =
      LoadErrors("time: {t_end: 100}\ntarget: {cells: 100000}\nmaterial: {conductivity: 0}\n");
  EXPECT_NE(fine.find("time.t_end = 100: the run's history would hold 1.12e+10 bytes (2001 "
                      "control steps of 100000 cells"),
            std::string::npos)
      << fine;
}

TEST(RunCost, ValidationRefusesSubstepsThatWouldNotAdvanceThePlant) {
  EXPECT_EQ(LoadErrors("", {{"time.plant_dt=1.0e-12"}}),
            "--set time.plant_dt=1.0e-12:1:15: time.plant_dt = 1e-12 gives 5e+10 plant steps per "
            "control step (time.control_dt = 0.05), more than the budget of 1e+06; use a longer "
            "time.plant_dt");
}

TEST(RunCost, ValidationRefusesPlantWorkBeyondTheBudget) {
  // 1e5 substeps per step, 2400 steps, 10000 cells: 2.4e12 cell updates (days of computing).
  const std::string text =
      "time: {t_end: 120, plant_dt: 5.0e-7}\ntarget: {cells: 10000}\nmaterial: {conductivity: 0}\n";
  EXPECT_EQ(LoadErrors(text),
            "s.yaml:1:30: time.plant_dt = 5e-07: the plant would make 2.4e+12 cell updates "
            "(100000 plant steps per control step, 2400 control steps, 10000 cells; time.t_end, "
            "target.cells), more than the budget of 1e+12; use a longer time.plant_dt, a shorter "
            "time.t_end or fewer target.cells");
}

TEST(RunCost, HeavyButBoundedRunsStayValid) {
  // The shipped sweep tests' long crawl: 600 s over 1400 cells, 0.94 GB of history.
  EXPECT_EQ(LoadErrors("time: {t_end: 600}\ntarget: {cells: 1400}\n"), "(no error)");
  // 100,000 cells for the default 12 s: 1.35 GB.
  EXPECT_EQ(LoadErrors("target: {cells: 100000}\nmaterial: {conductivity: 0}\n"), "(no error)");
}

}  // namespace
}  // namespace curesim::config
