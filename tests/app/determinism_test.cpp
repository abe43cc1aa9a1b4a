// Determinism: the same binary, scenario, overrides and seed give bit-identical datasets. Every
// shipped scenario (so whatever estimator and controller it uses) is run twice, briefly, with
// `curesim run`; every dataset but the wall-clock /controller/solve_time, and every metric but
// the solve_time_* ones, must be equal bit for bit (NaN payloads and the sign of zero included).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "support/command.hpp"
#include "support/hdf5_reader.hpp"
#include "support/test_directory.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using support::H5Reader;

const fs::path kSourceDir = CURESIM_SOURCE_DIR;

bool IsTiming(const std::string& path) { return path == "/controller/solve_time"; }

fs::path RunShort(const std::string& scenario, const fs::path& out, const std::string& extra = "") {
  const auto r =
      testing::RunCuresim("run " + testing::ShellWord(kSourceDir / "scenarios" / scenario) +
                              " --set time.t_end=1.5 --set output.level=full " + extra + " -o " +
                              testing::ShellWord(out) + " --quiet",
                          out.parent_path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

// Absolute paths of every dataset, in name order. (Not H5Reader::ListDatasets: inlined here, its
// "/" + name draws GCC 12's false -Wrestrict warning.)
std::vector<std::string> Datasets(const H5Reader& file) {
  std::vector<std::string> paths;
  support::H5Check(
      H5Lvisit(
          file.file(), H5_INDEX_NAME, H5_ITER_INC,
          [](hid_t group, const char* name, const H5L_info_t*, void* data) -> herr_t {
            H5O_info_t info{};
#if H5_VERSION_GE(1, 12, 0)
            if (H5Oget_info_by_name3(group, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0)
              return -1;
#else
            if (H5Oget_info_by_name2(group, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0)
              return -1;
#endif
            if (info.type == H5O_TYPE_DATASET) {
              std::string path(1, '/');
              static_cast<std::vector<std::string>*>(data)->push_back(path.append(name));
            }
            return 0;
          },
          &paths),
      "listing datasets");
  return paths;
}

bool BitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

class Determinism : public ::testing::TestWithParam<std::string> {};

TEST_P(Determinism, SameScenarioAndSeedGiveBitIdenticalDatasets) {
  const std::string name = fs::path(GetParam()).stem().string();
  const testing::TestDirectory directory("determinism-" + name);
  const fs::path& dir = directory.path();
  const H5Reader a(RunShort(GetParam(), dir / "a.h5").string());
  const H5Reader b(RunShort(GetParam(), dir / "b.h5").string());

  const std::vector<std::string> datasets = Datasets(a);
  ASSERT_EQ(datasets, Datasets(b));
  int compared = 0;
  for (const std::string& path : datasets) {
    if (IsTiming(path)) continue;
    if (a.DatasetType(path).type_class == H5T_STRING) {
      EXPECT_EQ(a.ReadStringDataset(path), b.ReadStringDataset(path)) << path;
    } else {
      const auto va = a.ReadDoubles(path);
      const auto vb = b.ReadDoubles(path);
      EXPECT_EQ(va.shape, vb.shape) << path;
      EXPECT_TRUE(BitwiseEqual(va.values, vb.values)) << path << " differs between two runs";
    }
    ++compared;
  }
  EXPECT_GE(compared, 15);

  const std::vector<std::string> metrics = a.AttributeNames("/metrics");
  ASSERT_EQ(metrics, b.AttributeNames("/metrics"));
  for (const std::string& metric : metrics) {
    if (metric.starts_with("solve_time_")) continue;
    const double ma = a.ReadDoubleAttribute("/metrics", metric);
    const double mb = b.ReadDoubleAttribute("/metrics", metric);
    EXPECT_EQ(std::memcmp(&ma, &mb, sizeof ma), 0) << "/metrics@" << metric;
  }
  EXPECT_EQ(a.ReadInt64Attribute("/", "seed"), b.ReadInt64Attribute("/", "seed"));
  EXPECT_EQ(a.ReadStringAttribute("/", "status"), b.ReadStringAttribute("/", "status"));

  // Not vacuous: another seed draws other camera noise.
  const H5Reader c(RunShort(GetParam(), dir / "c.h5", "--seed 12345").string());
  EXPECT_FALSE(BitwiseEqual(a.ReadDoubles("/sensor/temperature").values,
                            c.ReadDoubles("/sensor/temperature").values));
}

std::vector<std::string> ShippedScenarios() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(kSourceDir / "scenarios")) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Shipped, Determinism, ::testing::ValuesIn(ShippedScenarios()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = fs::path(info.param).stem().string();
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace curesim
