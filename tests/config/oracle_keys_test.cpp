// The oracle's keys (controller.oracle.*): defaults that validate, bounds with their position,
// unknown keys named with a suggestion.
#include <gtest/gtest.h>

#include "curesim/config/scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::LoadErrors;
using testing::OverrideErrors;

TEST(OracleKeys, DefaultsValidate) {
  EXPECT_EQ(LoadErrors("controller: {type: oracle}\n"), "(no error)");
  EXPECT_EQ(LoadErrors("controller:\n  type: oracle\n  oracle: {node_spacing: 0.05, "
                       "time_weight: 0, max_evaluations: 10, tolerance: 1e-4}\n"),
            "(no error)");
}

TEST(OracleKeys, BadValuesAndUnknownKeysNameTheKeyAndPosition) {
  EXPECT_EQ(OverrideErrors("controller.oracle.node_spacing=0"),
            "--set controller.oracle.node_spacing=0:1:32: controller.oracle.node_spacing = 0 "
            "must be in [0.001, 10]");
  EXPECT_EQ(LoadErrors("controller:\n  oracle: {time_weight: -1}\n"),
            "s.yaml:2:25: controller.oracle.time_weight = -1 must be >= 0");
  EXPECT_EQ(LoadErrors("controller:\n  oracle: {max_evaluation: 10}\n"),
            "s.yaml:2:12: controller.oracle.max_evaluation: unknown key; did you mean "
            "'max_evaluations'?");
}

}  // namespace
}  // namespace curesim::config
