// `target.absorption: {image: FILE.csv}`: a CSV image read into the map form, laid over the
// panel with each pixel's value at its centre, and the messages for a bad image.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <string>
#include <vector>

#include "curesim/common/errors.hpp"
#include "curesim/common/text.hpp"
#include "curesim/config/load.hpp"
#include "curesim/plant/grid.hpp"
#include "support/config_helpers.hpp"
#include "support/test_directory.hpp"

namespace curesim::config {
namespace {

// A 0.4 x 0.2 m panel of 40 x 20 cells whose absorption is the image `image`.
std::string Panel(const std::string& image) {
  return "target: {length: 0.4, cells: 40, width: 0.2, cells_across: 20, absorption: {image: " +
         image + "}}\nactuator: {x_start: 0.1, x_end: 0.3}\n";
}

// An HDF5 file holding `values` of `shape` at `dataset`.
void WriteHdf5(const std::filesystem::path& file, const std::string& dataset,
               const std::vector<hsize_t>& shape, const std::vector<double>& values) {
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t groups = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(groups, 1);
  const hid_t space = H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
  const hid_t d =
      H5Dcreate2(f, dataset.c_str(), H5T_IEEE_F64LE, space, groups, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  EXPECT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Pclose(groups);
  H5Fclose(f);
}

std::string Errors(const std::filesystem::path& scenario) {
  try {
    LoadScenarioFile(scenario.string(), {});
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AbsorptionImage, PixelsSitAtTheCentresOfTheirShareOfThePanel) {
  testing::TestDirectory dir("absorption-image-centres");
  testing::WriteFile(dir / "eta.csv",
                     "# eta over 4 x 2 pixels, row 0 at y = 0\n"
                     "1.0, 0.5, 2, 1.25\n"
                     "\n"
                     "0.75,1,1,3e-1\n");
  testing::WriteFile(dir / "s.yaml", Panel("eta.csv"));
  const Scenario s = LoadScenarioFile((dir / "s.yaml").string(), {});
  const Profile& map = s.target.absorption;
  ASSERT_EQ(map.x.size(), 4u);
  ASSERT_EQ(map.y.size(), 2u);
  for (std::size_t c = 0; c < 4; ++c) EXPECT_NEAR(map.x[c], (c + 0.5) * 0.1, 1e-15);
  EXPECT_NEAR(map.y[0], 0.05, 1e-15);
  EXPECT_NEAR(map.y[1], 0.15, 1e-15);
  EXPECT_EQ(map.values, (std::vector<double>{1.0, 0.5, 2.0, 1.25, 0.75, 1.0, 1.0, 0.3}));
  // Written out, the image is the map it was read into: the run file's scenario stands alone.
  const Scenario again = LoadScenarioText(ScenarioToYaml(s), "again.yaml", {});
  EXPECT_EQ(testing::Flatten(again), testing::Flatten(s));
}

TEST(AbsorptionImage, AnImageOfTheGridsSizeGivesEachCellItsPixel) {
  testing::TestDirectory dir("absorption-image-grid");
  std::string csv;
  std::vector<double> pixels;
  for (int r = 0; r < 20; ++r) {
    for (int c = 0; c < 40; ++c) {
      const double eta = 0.5 + 0.01 * c + 0.02 * r + (r > 8 && c > 20 ? 0.7 : 0.0);
      pixels.push_back(eta);
      csv += common::ShortestText(eta) + (c + 1 < 40 ? "," : "\n");
    }
  }
  testing::WriteFile(dir / "eta.csv", csv);
  testing::WriteFile(dir / "s.yaml", Panel("eta.csv"));
  const Scenario s = LoadScenarioFile((dir / "s.yaml").string(), {});
  const Eigen::VectorXd eta = plant::EvaluateAbsorption(
      s.target.absorption, plant::CellCentres(s.target.length, s.target.cells),
      plant::RowCentres(s.target));
  ASSERT_EQ(eta.size(), 800);
  for (Eigen::Index j = 0; j < eta.size(); ++j) EXPECT_NEAR(eta[j], pixels[j], 1e-12) << j;
}

TEST(AbsorptionImage, OneRowIsATableAlongX) {
  testing::TestDirectory dir("absorption-image-row");
  testing::WriteFile(dir / "eta.csv", "1, 2\n");
  testing::WriteFile(dir / "s.yaml",
                     "target: {length: 0.4, absorption: {image: eta.csv}}\n"
                     "actuator: {x_start: 0.1, x_end: 0.3}\n");
  const Scenario s = LoadScenarioFile((dir / "s.yaml").string(), {});
  EXPECT_EQ(s.target.absorption.y, std::vector<double>{});
  EXPECT_EQ(s.target.absorption.values, (std::vector<double>{1.0, 2.0}));
  EXPECT_NEAR(s.target.absorption.x[1], 0.3, 1e-15);
}

TEST(AbsorptionImage, AProblemNamesTheFileLineAndKey) {
  testing::TestDirectory dir("absorption-image-errors");
  const auto with = [&](const std::string& csv) {
    testing::WriteFile(dir / "eta.csv", csv);
    testing::WriteFile(dir / "s.yaml", Panel("eta.csv"));
    return Errors(dir / "s.yaml");
  };
  const std::string csv = (dir / "eta.csv").string();
  const std::string yaml = (dir / "s.yaml").string();
  EXPECT_EQ(with("1, 2\n1, x\n"),
            csv + ":2:4: target.absorption.image: expected a number, got 'x'");
  EXPECT_EQ(with("1, 2\n1, -1\n"), csv + ":2:4: target.absorption.image = -1 must be > 0");
  EXPECT_EQ(with("1, 2\n1, 2, 3\n"),
            csv + ":2:1: target.absorption.image: row 2 has 3 values, the rows before it 2");
  EXPECT_EQ(with("# nothing\n"), csv + ":1:1: target.absorption.image: has no rows of numbers");
  EXPECT_EQ(with("1\n2\n"), yaml + ":1:84: target.absorption.image: " + csv +
                                " has 1 column; an image needs at least 2 along x");
  testing::WriteFile(dir / "s.yaml", Panel("missing.csv"));
  EXPECT_EQ(Errors(dir / "s.yaml"), yaml + ":1:84: target.absorption.image: " +
                                        (dir / "missing.csv").string() + ": cannot open file");
  testing::WriteFile(dir / "s.yaml", "target: {absorption: {image: eta.csv, x: [0, 1]}}\n");
  EXPECT_EQ(Errors(dir / "s.yaml"),
            yaml + ":1:22: target.absorption: gives both an image and points; give one of them");
}

TEST(AbsorptionImage, AnHdf5DatasetReadsAsTheSameMap) {
  testing::TestDirectory dir("absorption-image-hdf5");
  const std::vector<double> pixels{1.0, 0.5, 2.0, 1.25, 0.75, 1.0, 1.0, 0.3};
  testing::WriteFile(dir / "eta.csv", "1.0, 0.5, 2, 1.25\n0.75, 1, 1, 0.3\n");
  WriteHdf5(dir / "run.h5", "/plant/absorption", {2, 4}, pixels);
  WriteHdf5(dir / "other.hdf5", "/maps/eta", {2, 4}, pixels);
  testing::WriteFile(dir / "csv.yaml", Panel("eta.csv"));
  testing::WriteFile(dir / "run.yaml", Panel("run.h5"));
  const auto flat = [&](const std::string& name) {
    return testing::Flatten(LoadScenarioFile((dir / name).string(), {}));
  };
  EXPECT_EQ(flat("run.yaml"), flat("csv.yaml"));  // the run file's true absorption by default
  testing::WriteFile(dir / "other.yaml",
                     "target: {length: 0.4, cells: 40, width: 0.2, cells_across: 20, "
                     "absorption: {image: other.hdf5, dataset: /maps/eta}}\n"
                     "actuator: {x_start: 0.1, x_end: 0.3}\n");
  EXPECT_EQ(flat("other.yaml"), flat("csv.yaml"));
}

TEST(AbsorptionImage, AnHdf5ProblemNamesTheFileAndTheDataset) {
  testing::TestDirectory dir("absorption-image-hdf5-errors");
  WriteHdf5(dir / "eta.h5", "/plant/absorption", {3}, {1.0, 1.0, 1.0});
  WriteHdf5(dir / "negative.h5", "/plant/absorption", {1, 2}, {1.0, -2.0});
  testing::WriteFile(dir / "junk.h5", "not HDF5\n");
  const std::string yaml = (dir / "s.yaml").string();
  const auto with = [&](const std::string& image, const std::string& extra = "") {
    testing::WriteFile(dir / "s.yaml", "target: {length: 0.4, absorption: {image: " + image +
                                           extra + "}}\nactuator: {x_start: 0.1, x_end: 0.3}\n");
    return Errors(dir / "s.yaml");
  };
  const std::string at = yaml + ":1:43: target.absorption.image: " + (dir / "").string();
  EXPECT_EQ(with("eta.h5"), at + "eta.h5: dataset '/plant/absorption' is not two-dimensional "
                                 "(rows over y, columns over x)");
  EXPECT_EQ(with("eta.h5", ", dataset: /eta"),
            at + "eta.h5: has no dataset '/eta' (target.absorption.dataset)");
  EXPECT_EQ(with("negative.h5"), at + "negative.h5: pixel (0, 1) = -2 must be > 0");
  EXPECT_EQ(with("junk.h5").rfind(at + "junk.h5: opening it as HDF5 failed", 0), 0u);
  testing::WriteFile(dir / "eta.csv", "1, 2\n");
  EXPECT_EQ(with("eta.csv", ", dataset: /eta"),
            at + "eta.csv is not HDF5 (*.h5, *.hdf5); target.absorption.dataset names a "
                 "dataset of an HDF5 image only");
}

}  // namespace
}  // namespace curesim::config
