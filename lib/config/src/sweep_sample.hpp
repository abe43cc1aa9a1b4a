#pragma once
// The `sample:` section of a sweep file (sweep_file.hpp): the number of samples, the seed and
// method of the draws and one distribution per key (parameter_draws.hpp), read strictly with
// positions; and the drawn values as override texts.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "curesim/config/parameter_draws.hpp"
#include "document.hpp"
#include "override_key.hpp"

namespace curesim::config {

struct SampleDraw {
  OverrideKey key;
  Distribution distribution;
  Origin origin;  // the distribution's: where a problem of a drawn value is reported
};

struct SampleSection {
  std::size_t count = 1;
  std::uint64_t seed = 0;
  SamplingMethod method = SamplingMethod::kRandom;
  std::vector<SampleDraw> draws;  // in the order written
};

// The section at `node`; nothing when it is null (absent). Every problem goes to `diagnostics`
// (the section returned is then incomplete).
std::optional<SampleSection> ReadSampleSection(const Node& node, Diagnostics& diagnostics);

// texts[i][k]: the value of draw k in sample i as override text, common::ShortestText, which reads
// back as the same double. A value that is not finite (a distribution too wide for a double) is
// reported at its distribution, once per key.
std::vector<std::vector<std::string>> DrawTexts(const SampleSection& section,
                                                Diagnostics& diagnostics);

}  // namespace curesim::config
