// Occupancy grid maps (see occupancy_map.hpp).
#include "mvltl/spec/occupancy_map.hpp"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <array>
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

// A map's YAML: its mapping, the file its data key names (relative to the YAML's folder) and
// its resolution (> 0); `what` lists the keys for the message of a file that is no mapping.
struct MapYaml {
  YAML::Node root;
  std::string data_path;
  double resolution = 0;
};

MapYaml read_map_yaml(const std::string& yaml_path, const char* data_key, const char* data_what, const char* what) {
  const std::string text = read_input_file(yaml_path);
  MapYaml m;
  try {
    m.root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw SpecError(yaml_path, "", "syntax error: " + e.msg);
  }
  if (!m.root.IsMap()) throw SpecError(yaml_path, "", std::string("expected a mapping (") + what + ")");
  const YAML::Node data = m.root[data_key];
  if (!data.IsDefined() || !data.IsScalar() || data.Scalar().empty())
    throw SpecError(yaml_path, data_key, std::string("missing: ") + data_what + ", relative to this file");
  m.data_path = data.Scalar()[0] == '/' ? data.Scalar() : folder_of(yaml_path) + data.Scalar();
  m.resolution = number_key(m.root, yaml_path, "resolution", true, 0);
  if (!(m.resolution > 0)) throw SpecError(yaml_path, "resolution", "must be > 0 (metres per cell)");
  return m;
}

}  // namespace

OccupancyGrid load_occupancy_map(const std::string& yaml_path) {
  const MapYaml m = read_map_yaml(yaml_path, "image", "the map's image file (PGM or PNG)",
                                  "map_server: image, resolution, origin, ...");
  const YAML::Node& root = m.root;
  OccupancyGrid grid;
  grid.resolution = m.resolution;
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

  const std::string& image_path = m.data_path;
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
    throw SpecError(yaml_path, "image", "'" + root["image"].Scalar() + "': expected a .pgm or .png image");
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
  // One layer of voxels: the same merge (runs along x, merged across y).
  VoxelGrid layer;
  layer.nx = grid.width, layer.ny = grid.height, layer.nz = 1;
  layer.resolution = grid.resolution;
  layer.origin = geometry::Point(grid.origin_x, grid.origin_y, 0);
  layer.occupied.resize(grid.cells.size());
  for (int col = 0; col < grid.width; ++col)
    for (int row = 0; row < grid.height; ++row) {
      const MapCell c = grid.at(col, row);
      layer.occupied[static_cast<std::size_t>(col) * grid.height + row] =
          c == MapCell::occupied || (unknown_is_obstacle && c == MapCell::unknown);
    }
  std::vector<geometry::Shape> out;
  for (const geometry::Shape& box : occupied_boxes(layer))
    out.push_back(geometry::Shape::box(2, geometry::Point(box.min.x(), box.min.y(), 0),
                                       geometry::Point(box.max.x(), box.max.y(), 0)));
  return out;
}

namespace {

// The .npy array: magic, version, a header dict (descr, fortran_order, shape), the data.
std::vector<std::uint8_t> read_npy(const std::string& path, int (&shape)[3]) {
  const std::string data = read_input_bytes(path);
  auto fail = [&](const std::string& what) -> void { throw SpecError(path, "", "not a readable .npy voxel array: " + what); };
  if (data.size() < 10 || data.compare(0, 6, "\x93NUMPY") != 0) fail("no NumPy magic");
  const int major = static_cast<unsigned char>(data[6]);
  const std::size_t len_bytes = major == 1 ? 2 : 4;
  if (major < 1 || major > 3) fail("version " + std::to_string(major));
  std::size_t header_len = 0;
  for (std::size_t b = 0; b < len_bytes; ++b) header_len |= static_cast<std::size_t>(static_cast<unsigned char>(data[8 + b])) << (8 * b);
  const std::size_t start = 8 + len_bytes + header_len;
  if (start > data.size()) fail("header longer than the file");
  const std::string header = data.substr(8 + len_bytes, header_len);
  auto value_of = [&](const std::string& key) {
    const auto at = header.find("'" + key + "'");
    if (at == std::string::npos) fail("no " + key + " in the header");
    return header.substr(header.find(':', at) + 1);
  };
  const std::string descr_text = value_of("descr");
  const auto q0 = descr_text.find('\''), q1 = descr_text.find('\'', q0 + 1);
  const std::string descr = descr_text.substr(q0 + 1, q1 - q0 - 1);
  if (value_of("fortran_order").find("True") < value_of("fortran_order").find(',')) fail("Fortran order (save it in C order)");
  const std::string shape_text = value_of("shape");
  std::vector<long long> dims;
  for (std::size_t i = shape_text.find('(') + 1; i < shape_text.size() && shape_text[i] != ')'; ++i)
    if (std::isdigit(static_cast<unsigned char>(shape_text[i]))) {
      long long v = 0;
      while (i < shape_text.size() && std::isdigit(static_cast<unsigned char>(shape_text[i]))) v = 10 * v + (shape_text[i++] - '0');
      dims.push_back(v);
      --i;
    }
  if (dims.size() != 3) fail("expected a 3D array (nx, ny, nz), got " + std::to_string(dims.size()) + " dimensions");
  const long long count = dims[0] * dims[1] * dims[2];
  if (count < 1 || count > kMaxMapCells) fail("size (at most 2^26 voxels)");
  std::size_t item = 0;
  const char kind = descr.size() >= 2 ? descr[1] : '?';
  if (descr.size() >= 3) item = static_cast<std::size_t>(std::stoul(descr.substr(2)));
  if (descr.size() >= 1 && descr[0] == '>' && item > 1) fail("big-endian data");
  if (!((kind == 'b' && item == 1) || ((kind == 'u' || kind == 'i') && (item == 1 || item == 2 || item == 4 || item == 8)) ||
        (kind == 'f' && (item == 4 || item == 8))))
    fail("dtype " + descr + " (bool, integers or floats)");
  if (data.size() - start < static_cast<std::size_t>(count) * item) fail("the data is shorter than the shape");
  std::vector<std::uint8_t> out(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const char* p = data.data() + start + i * item;
    bool nonzero = false;
    if (kind == 'f' && item == 4) { float f; std::memcpy(&f, p, 4); nonzero = f != 0.0f; }
    else if (kind == 'f') { double d; std::memcpy(&d, p, 8); nonzero = d != 0.0; }
    else for (std::size_t b = 0; b < item; ++b) nonzero = nonzero || p[b] != 0;
    out[i] = nonzero ? 1 : 0;
  }
  for (int k = 0; k < 3; ++k) shape[k] = static_cast<int>(dims[static_cast<std::size_t>(k)]);
  return out;
}

}  // namespace

VoxelGrid load_voxel_map(const std::string& yaml_path) {
  const MapYaml m = read_map_yaml(yaml_path, "voxels", "the .npy occupancy array", "voxel map: voxels, resolution, origin");
  const YAML::Node& root = m.root;
  VoxelGrid grid;
  grid.resolution = m.resolution;
  const YAML::Node origin = root["origin"];
  if (!origin.IsSequence() || origin.size() != 3) throw SpecError(yaml_path, "origin", "expected [x, y, z]: voxel (0, 0, 0)'s lower corner");
  try {
    for (int k = 0; k < 3; ++k) grid.origin[k] = origin[k].as<double>();
  } catch (const YAML::Exception&) {
    throw SpecError(yaml_path, "origin", "expected numbers [x, y, z]");
  }
  int shape[3] = {0, 0, 0};
  grid.occupied = read_npy(m.data_path, shape);
  grid.nx = shape[0], grid.ny = shape[1], grid.nz = shape[2];
  return grid;
}

std::vector<geometry::Shape> occupied_boxes(const VoxelGrid& grid) {
  using Rect = std::array<int, 4>;  // i0, i1, j0, j1 (half-open) of one layer
  std::vector<geometry::Shape> out;
  std::map<Rect, int> open;         // rectangle -> the layer it started
  const double r = grid.resolution;
  auto close = [&](const Rect& rect, int k0, int k1) {
    out.push_back(geometry::Shape::box(3, grid.origin + r * geometry::Point(rect[0], rect[2], k0),
                                       grid.origin + r * geometry::Point(rect[1], rect[3], k1)));
  };
  for (int k = 0; k <= grid.nz; ++k) {
    std::map<Rect, int> next;
    if (k < grid.nz) {
      // This layer's rectangles: runs along i, merged across j (as the 2D maps' rows).
      std::map<std::pair<int, int>, int> runs;  // run [i0, i1) -> the j it started
      std::vector<Rect> layer;
      for (int j = 0; j <= grid.ny; ++j) {
        std::map<std::pair<int, int>, int> now;
        if (j < grid.ny)
          for (int i = 0; i < grid.nx;) {
            if (!grid.at(i, j, k)) { ++i; continue; }
            const int i0 = i;
            while (i < grid.nx && grid.at(i, j, k)) ++i;
            const auto it = runs.find({i0, i});
            now[{i0, i}] = it != runs.end() ? it->second : j;
          }
        for (const auto& [run, j0] : runs)
          if (!now.count(run)) layer.push_back({run.first, run.second, j0, j});
        runs.swap(now);
      }
      for (const Rect& rect : layer) {
        const auto it = open.find(rect);
        next[rect] = it != open.end() ? it->second : k;
      }
    }
    for (const auto& [rect, k0] : open)
      if (!next.count(rect)) close(rect, k0, k);
    open.swap(next);
  }
  return out;
}

}  // namespace mvltl::spec
