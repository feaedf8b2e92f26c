// Bindings of the geometry module: shapes (point-in-shape, nearest point, distance) and the
// labeller, so that Python asks the planner's own geometry (no second copy of it in Python).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "mvltl/geometry/labels.hpp"
#include "mvltl/geometry/shape.hpp"
#include "mvltl/spec/spec.hpp"

namespace py = pybind11;
namespace geo = mvltl::geometry;

namespace {

// A point from a sequence of 2 or 3 numbers (z = 0 for a 2D point).
geo::Point to_point(const std::vector<double>& x, int dimension) {
  if (static_cast<int>(x.size()) < dimension || x.size() > 3)
    throw std::invalid_argument("expected a point of " + std::to_string(dimension) + " coordinates, got " +
                                std::to_string(x.size()));
  geo::Point p = geo::Point::Zero();
  for (int i = 0; i < dimension; ++i) p[i] = x[static_cast<std::size_t>(i)];
  return p;
}

py::array_t<double> from_point(const geo::Point& p, int dimension) {
  py::array_t<double> out(dimension);
  for (int i = 0; i < dimension; ++i) out.mutable_at(i) = p[i];
  return out;
}

}  // namespace

void bind_geometry(py::module_& m) {
  py::class_<geo::Shape>(m, "Shape", "A closed shape of the spec schema (geometry/shape.hpp).")
      .def_readonly("dimension", &geo::Shape::dimension)
      .def("contains", [](const geo::Shape& s, const std::vector<double>& x) {
             return geo::contains(s, to_point(x, s.dimension));
           }, py::arg("x"), "Whether the closed shape contains x.")
      .def("nearest", [](const geo::Shape& s, const std::vector<double>& x) {
             return from_point(geo::closest_point(s, to_point(x, s.dimension)), s.dimension);
           }, py::arg("x"), "The shape's point nearest to x (x itself inside).")
      .def("distance", [](const geo::Shape& s, const std::vector<double>& x) {
             return geo::distance(s, to_point(x, s.dimension));
           }, py::arg("x"), "Euclidean distance from x to the shape (0 inside).");
  m.def("parse_shape", &mvltl::spec::parse_shape, py::arg("text"), py::arg("dimension"),
        py::arg("source_name") = "<shape>",
        "A Shape from the JSON/YAML text of one spec shape, validated as in a spec (raises SpecError).");

  py::class_<geo::Labeler>(m, "Labeler", "L_X of a spec: the APs holding at a point (geometry/labels.hpp).")
      .def(py::init([](const mvltl::spec::Spec& spec) { return geo::Labeler(spec.workspace, spec.defined_aps()); }),
           py::arg("spec"), "Every AP the spec defines (regions, start_label, obstacle label).")
      .def_property_readonly("aps", &geo::Labeler::aps)
      .def_property_readonly("dimension", &geo::Labeler::dimension)
      .def("labels", [](const geo::Labeler& l, const std::vector<double>& x) {
             return l.names(l.mask(to_point(x, l.dimension())));
           }, py::arg("x"), "The names of the APs holding at x, in AP order.");
}
