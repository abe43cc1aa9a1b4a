#pragma once
// An absorption image: a CSV file or an HDF5 dataset of eta over the panel, read into the map
// form of `target.absorption` (scenario.hpp), so that everything downstream (validation, the
// plant's bilinear interpolation, the scenario written to the run file) treats it as a map.
//
// The image is R rows by C columns, row r at y, column c at x, row 0 at the smallest y: the order
// of the run file's (y, x) fields, so that `/plant/absorption` written out with numpy reads back
// as the same map. Pixel (r, c) is a cell of the panel divided into R x C equal cells, its value
// at its centre ((c + 1/2) L / C, (r + 1/2) W / R); between centres the map interpolates
// bilinearly, beyond the outer centres it holds the edge value. An image of one row is a table in
// x (uniform across). At most kMaxImagePixels pixels, at least 2 columns.
//
// CSV: one row per line, numbers separated by commas (spaces around them allowed), each in the
// scenario's number grammar; empty lines and lines starting with '#' are skipped. HDF5 (a file
// named *.h5 or *.hdf5): a two-dimensional numeric dataset of shape (R, C), `dataset` naming it,
// "/plant/absorption" by default, so that a run file's true absorption can be fed back.

#include <cstddef>
#include <optional>
#include <string>

#include "curesim/config/scenario.hpp"
#include "document.hpp"

namespace curesim::config {

inline constexpr std::size_t kMaxImagePixels = 250000;
inline constexpr const char* kDefaultImageDataset = "/plant/absorption";

// Where the image is and what it covers. `path` is as written in the scenario; a relative one is
// taken from `base_directory` (the scenario file's directory).
struct AbsorptionImageSource {
  std::string path;
  std::string dataset;  // HDF5 only; empty: kDefaultImageDataset
  std::string base_directory;
  double length_m = 0.0;
  double width_m = 0.0;
};

// The map, or nothing with every problem reported to `diagnostics`: the file's own problems at
// `at` (the `image` key's value) under `key_path`, a CSV's content problems at the line and
// column of the CSV file itself.
std::optional<Profile> ReadAbsorptionImage(const AbsorptionImageSource& source, const Origin& at,
                                           const std::string& key_path, const Bounds& bounds,
                                           Diagnostics& diagnostics);

}  // namespace curesim::config
