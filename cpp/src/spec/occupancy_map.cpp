// Occupancy grid maps (see occupancy_map.hpp).
#include "mvltl/spec/occupancy_map.hpp"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <utility>

#include "mvltl/spec/spec.hpp"

namespace mvltl::spec {
namespace {

constexpr long long kMaxMapCells = 64LL << 20;  // 8192 x 8192

std::string folder_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// A grey image, row 0 at the top, values 0..255.
struct Grey {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};

Grey read_pgm(const std::string& path, const std::string& data) {
  std::size_t at = 0;
  auto fail = [&](const std::string& what) -> void { throw SpecError(path, "", "not a readable PGM image: " + what); };
  auto skip_space = [&] {
    while (at < data.size()) {
      if (data[at] == '#') {
        while (at < data.size() && data[at] != '\n') ++at;
      } else if (std::isspace(static_cast<unsigned char>(data[at]))) {
        ++at;
      } else {
        break;
      }
    }
  };
  auto number = [&]() -> long long {
    skip_space();
    long long v = 0;
    const std::size_t start = at;
    while (at < data.size() && std::isdigit(static_cast<unsigned char>(data[at])) && at - start < 9) v = 10 * v + (data[at++] - '0');
    if (at == start) fail("expected a number at byte " + std::to_string(at));
    return v;
  };
  if (data.size() < 2 || data[0] != 'P' || (data[1] != '2' && data[1] != '5')) fail("no P2 / P5 header");
  const bool binary = data[1] == '5';
  at = 2;
  const long long w = number(), h = number(), maxval = number();
  if (w < 1 || h < 1 || w * h > kMaxMapCells) fail("size " + std::to_string(w) + " x " + std::to_string(h) + " (at most 8192 x 8192)");
  if (maxval < 1 || maxval > 255) fail("maxval " + std::to_string(maxval) + " (8-bit images only)");
  Grey g{static_cast<int>(w), static_cast<int>(h), {}};
  g.pixels.resize(static_cast<std::size_t>(w * h));
  if (binary) {
    ++at;  // the single whitespace after maxval
    if (data.size() - std::min(at, data.size()) < g.pixels.size()) fail("the pixel data is shorter than " + std::to_string(w) + " x " + std::to_string(h));
    for (std::size_t i = 0; i < g.pixels.size(); ++i)
      g.pixels[i] = static_cast<std::uint8_t>(static_cast<unsigned char>(data[at + i]) * 255 / maxval);
  } else {
    for (auto& p : g.pixels) p = static_cast<std::uint8_t>(std::min<long long>(number(), maxval) * 255 / maxval);
  }
  return g;
}

Grey read_png(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    throw SpecError(path, "", std::string("not a readable PNG image: ") + image.message);
  image.format = PNG_FORMAT_GRAY;  // libpng converts colour (and drops alpha over black)
  if (static_cast<long long>(image.width) * image.height > kMaxMapCells) {
    png_image_free(&image);
    throw SpecError(path, "", "the image has more than 8192 x 8192 pixels");
  }
  Grey g{static_cast<int>(image.width), static_cast<int>(image.height), {}};
  g.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, g.pixels.data(), 0, nullptr)) {
    const std::string message = image.message;
    png_image_free(&image);
    throw SpecError(path, "", "not a readable PNG image: " + message);
  }
  return g;
}

double number_key(const YAML::Node& root, const std::string& file, const char* key, bool required, double fallback) {
  const YAML::Node n = root[key];
  if (!n.IsDefined() || n.IsNull()) {
    if (required) throw SpecError(file, key, "missing (a map_server YAML needs image, resolution and origin)");
    return fallback;
  }
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw SpecError(file, key, "must be a finite number");
    return v;
  } catch (const YAML::Exception&) {
    throw SpecError(file, key, "expected a number, got '" + (n.IsScalar() ? n.Scalar() : std::string("a list or mapping")) + "'",
                    n.Mark().is_null() ? 0 : n.Mark().line + 1, n.Mark().is_null() ? 0 : n.Mark().column + 1);
  }
}

}  // namespace

OccupancyGrid load_occupancy_map(const std::string& yaml_path) {
  const std::string text = read_input_file(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw SpecError(yaml_path, "", "syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw SpecError(yaml_path, "", "expected a map_server mapping (image, resolution, origin, ...)");
  const YAML::Node image = root["image"];
  if (!image.IsDefined() || !image.IsScalar() || image.Scalar().empty())
    throw SpecError(yaml_path, "image", "missing: the map's image file (PGM or PNG), relative to this file");
  OccupancyGrid grid;
  grid.resolution = number_key(root, yaml_path, "resolution", true, 0);
  if (!(grid.resolution > 0)) throw SpecError(yaml_path, "resolution", "must be > 0 (metres per cell)");
  const YAML::Node origin = root["origin"];
  if (!origin.IsSequence() || origin.size() < 2 || origin.size() > 3)
    throw SpecError(yaml_path, "origin", "expected [x, y, yaw]: the pose of the lower-left pixel");
  try {
    grid.origin_x = origin[0].as<double>();
    grid.origin_y = origin[1].as<double>();
    if (origin.size() == 3 && origin[2].as<double>() != 0.0)
      throw SpecError(yaml_path, "origin", "a rotated map (yaw != 0) is not supported: rotate the image instead");
  } catch (const YAML::Exception&) {
    throw SpecError(yaml_path, "origin", "expected numbers [x, y, yaw]");
  }
  const double occupied = number_key(root, yaml_path, "occupied_thresh", false, 0.65);
  const double free = number_key(root, yaml_path, "free_thresh", false, 0.196);
  if (!(free >= 0 && free <= occupied && occupied <= 1))
    throw SpecError(yaml_path, "occupied_thresh", "thresholds must satisfy 0 <= free_thresh <= occupied_thresh <= 1");
  const double negate = number_key(root, yaml_path, "negate", false, 0);
  if (negate != 0 && negate != 1) throw SpecError(yaml_path, "negate", "must be 0 or 1");
  if (const YAML::Node mode = root["mode"]; mode.IsDefined() && !(mode.IsScalar() && mode.Scalar() == "trinary"))
    throw SpecError(yaml_path, "mode", "only map_server's trinary mode is supported");

  const std::string image_path = image.Scalar()[0] == '/' ? image.Scalar() : folder_of(yaml_path) + image.Scalar();
  const auto ends_with = [&](const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    return image_path.size() >= n && image_path.compare(image_path.size() - n, n, suffix) == 0;
  };
  Grey grey;
  if (ends_with(".png") || ends_with(".PNG")) {
    read_input_bytes(image_path);  // the same checks as every input (missing, FIFO, size), naming the file
    grey = read_png(image_path);
  } else if (ends_with(".pgm") || ends_with(".PGM")) {
    grey = read_pgm(image_path, read_input_bytes(image_path));
  } else {
    throw SpecError(yaml_path, "image", "'" + image.Scalar() + "': expected a .pgm or .png image");
  }
  grid.width = grey.width;
  grid.height = grey.height;
  grid.cells.resize(grey.pixels.size());
  for (int row = 0; row < grey.height; ++row)      // image row 0 is the top
    for (int col = 0; col < grey.width; ++col) {
      const double p = grey.pixels[static_cast<std::size_t>(row) * grey.width + col] / 255.0;
      const double occ = negate != 0 ? p : 1.0 - p;
      const MapCell c = occ > occupied ? MapCell::occupied : occ < free ? MapCell::free : MapCell::unknown;
      grid.cells[static_cast<std::size_t>(grey.height - 1 - row) * grey.width + col] = c;
    }
  return grid;
}

std::vector<geometry::Shape> occupied_boxes(const OccupancyGrid& grid, bool unknown_is_obstacle) {
  auto blocked = [&](int col, int row) {
    const MapCell c = grid.at(col, row);
    return c == MapCell::occupied || (unknown_is_obstacle && c == MapCell::unknown);
  };
  std::vector<geometry::Shape> out;
  std::map<std::pair<int, int>, int> open;  // run [c0, c1) -> the row it started
  auto close = [&](std::pair<int, int> run, int first_row, int end_row) {
    const double r = grid.resolution;
    out.push_back(geometry::Shape::box(2, geometry::Point(grid.origin_x + run.first * r, grid.origin_y + first_row * r, 0),
                                       geometry::Point(grid.origin_x + run.second * r, grid.origin_y + end_row * r, 0)));
  };
  for (int row = 0; row <= grid.height; ++row) {
    std::map<std::pair<int, int>, int> next;
    if (row < grid.height)
      for (int col = 0; col < grid.width;) {
        if (!blocked(col, row)) {
          ++col;
          continue;
        }
        const int start = col;
        while (col < grid.width && blocked(col, row)) ++col;
        const auto run = std::make_pair(start, col);
        const auto it = open.find(run);
        next[run] = it != open.end() ? it->second : row;
      }
    for (const auto& [run, first_row] : open)
      if (!next.count(run)) close(run, first_row, row);
    open.swap(next);
  }
  return out;
}

}  // namespace mvltl::spec
