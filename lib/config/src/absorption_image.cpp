// Reading an absorption image into a map (see the header).
#include "absorption_image.hpp"

#include <hdf5.h>

#include <filesystem>
#include <mutex>
#include <string_view>
#include <vector>

#include "curesim/common/errors.hpp"
#include "curesim/common/files.hpp"
#include "curesim/common/hdf5_support.hpp"
#include "curesim/common/text.hpp"
#include "reader.hpp"

namespace curesim::config {
namespace {

// The largest CSV image read: kMaxImagePixels numbers of up to ~30 characters each.
constexpr std::size_t kMaxImageFileBytes = std::size_t{32} << 20;

struct Pixels {
  std::size_t rows = 0;
  std::size_t columns = 0;
  std::vector<double> values;  // row-major
};

std::string_view Trimmed(std::string_view text) {
  const std::size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

// The CSV's rows, every number within `bounds`; the first problem goes to `diagnostics` at its
// line and column in the file (registered as its own source).
std::optional<Pixels> ParseCsv(const std::string& text, const std::string& file,
                               const std::string& key_path, const Bounds& bounds,
                               Diagnostics& diagnostics) {
  const int source = diagnostics.AddSource(file);
  Pixels pixels;
  int line_number = 0;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line(text.data() + start, end - start);
    ++line_number;
    start = end + 1;
    const std::string_view content = Trimmed(line);
    if (content.empty() || content.front() == '#') continue;
    std::size_t columns = 0;
    for (std::size_t field = 0; field <= line.size();) {
      const std::size_t comma = std::min(line.find(',', field), line.size());
      const std::string_view raw = line.substr(field, comma - field);
      const std::string_view cell = Trimmed(raw);
      const std::size_t lead = std::min(raw.find_first_not_of(" \t"), raw.size());
      const Origin at{source, line_number, static_cast<int>(field + lead) + 1};
      std::string problem;
      const std::optional<double> value = ParseNumberText(cell, bounds, problem);
      if (!value) {
        diagnostics.Add(at, key_path, problem);
        return std::nullopt;
      }
      if (pixels.values.size() >= kMaxImagePixels) {
        diagnostics.Add(at, key_path,
                        "has more than " + std::to_string(kMaxImagePixels) + " pixels");
        return std::nullopt;
      }
      pixels.values.push_back(*value);
      ++columns;
      field = comma + 1;
    }
    if (pixels.rows > 0 && columns != pixels.columns) {
      diagnostics.Add({source, line_number, 1}, key_path,
                      "row " + std::to_string(pixels.rows + 1) + " has " + std::to_string(columns) +
                          " values, the rows before it " + std::to_string(pixels.columns));
      return std::nullopt;
    }
    pixels.columns = columns;
    ++pixels.rows;
  }
  if (pixels.rows == 0) {
    diagnostics.Add({source, 1, 1}, key_path, "has no rows of numbers");
    return std::nullopt;
  }
  return pixels;
}

bool IsHdf5(const std::string& file) {
  const std::string extension = std::filesystem::path(file).extension().string();
  return extension == ".h5" || extension == ".hdf5";
}

// The two-dimensional numeric dataset `dataset` of the HDF5 file `file`, every value within
// `bounds`; the first problem goes to `diagnostics` at `at`.
std::optional<Pixels> ReadHdf5(const std::string& file, const std::string& dataset,
                               const Origin& at, const std::string& key_path, const Bounds& bounds,
                               Diagnostics& diagnostics) {
  namespace h5 = common::hdf5;
  const auto fail = [&](const std::string& message) {
    diagnostics.Add(at, key_path, file + ": " + message);
    return std::nullopt;
  };
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) return fail("cannot open file");
  const std::lock_guard<std::mutex> lock(h5::Hdf5Mutex());
  const h5::QuietHdf5Errors quiet;
  Pixels pixels;
  try {
    const h5::Handle f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                       "opening it as HDF5");
    if (H5Lexists(f.get(), dataset.c_str(), H5P_DEFAULT) <= 0) {
      return fail("has no dataset '" + dataset + "' (target.absorption.dataset)");
    }
    const h5::Handle d(H5Dopen2(f.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose,
                       "opening dataset '" + dataset + "'");
    const h5::Handle type(H5Dget_type(d.get()), H5Tclose, "reading the type of '" + dataset + "'");
    const H5T_class_t kind = H5Tget_class(type.get());
    if (kind != H5T_FLOAT && kind != H5T_INTEGER) {
      return fail("dataset '" + dataset + "' is not numeric");
    }
    const h5::Handle space(H5Dget_space(d.get()), H5Sclose,
                           "reading the shape of '" + dataset + "'");
    hsize_t shape[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space.get()) != 2) {
      return fail("dataset '" + dataset + "' is not two-dimensional (rows over y, columns over x)");
    }
    H5Sget_simple_extent_dims(space.get(), shape, nullptr);
    if (shape[0] == 0 || shape[1] == 0 || shape[0] * shape[1] > kMaxImagePixels) {
      return fail("dataset '" + dataset + "' is " + std::to_string(shape[0]) + " x " +
                  std::to_string(shape[1]) + "; an image has 1 to " +
                  std::to_string(kMaxImagePixels) + " pixels");
    }
    pixels.rows = shape[0];
    pixels.columns = shape[1];
    pixels.values.resize(shape[0] * shape[1]);
    h5::Check(
        H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, pixels.values.data()),
        "reading dataset '" + dataset + "'");
  } catch (const h5::Hdf5Failure& e) {
    return fail(e.what());
  }
  for (std::size_t i = 0; i < pixels.values.size(); ++i) {
    std::string problem;
    const std::string text = common::ShortestText(pixels.values[i]);
    if (!ParseNumberText(text, bounds, problem)) {
      return fail("pixel (" + std::to_string(i / pixels.columns) + ", " +
                  std::to_string(i % pixels.columns) + ") " + problem);
    }
  }
  return pixels;
}

// The pixel centres of `count` equal cells over [0, extent].
std::vector<double> PixelCentres(std::size_t count, double extent) {
  std::vector<double> centres(count);
  for (std::size_t i = 0; i < count; ++i) {
    centres[i] = (static_cast<double>(i) + 0.5) * extent / static_cast<double>(count);
  }
  return centres;
}

}  // namespace

std::optional<Profile> ReadAbsorptionImage(const AbsorptionImageSource& source, const Origin& at,
                                           const std::string& key_path, const Bounds& bounds,
                                           Diagnostics& diagnostics) {
  const std::filesystem::path given(source.path);
  const std::string file = given.is_absolute() || source.base_directory.empty()
                               ? source.path
                               : (std::filesystem::path(source.base_directory) / given).string();
  std::optional<Pixels> pixels;
  if (IsHdf5(file)) {
    pixels = ReadHdf5(file, source.dataset.empty() ? kDefaultImageDataset : source.dataset, at,
                      key_path, bounds, diagnostics);
  } else if (!source.dataset.empty()) {
    diagnostics.Add(at, key_path,
                    file + " is not HDF5 (*.h5, *.hdf5); target.absorption.dataset names a "
                           "dataset of an HDF5 image only");
    return std::nullopt;
  } else {
    std::string text;
    try {
      text = common::ReadInputFile(file, "absorption image", kMaxImageFileBytes);
    } catch (const common::InputError& e) {
      diagnostics.Add(at, key_path, file + ": " + e.diagnostics().front().message);
      return std::nullopt;
    }
    pixels = ParseCsv(text, file, key_path, bounds, diagnostics);
  }
  if (!pixels) return std::nullopt;
  if (pixels->columns < 2) {
    diagnostics.Add(at, key_path,
                    file + " has " + std::to_string(pixels->columns) +
                        " column; an image needs at least 2 along x");
    return std::nullopt;
  }
  Profile map;
  map.x = PixelCentres(pixels->columns, source.length_m);
  if (pixels->rows > 1) map.y = PixelCentres(pixels->rows, source.width_m);
  map.values = pixels->values;
  return map;
}

}  // namespace curesim::config
