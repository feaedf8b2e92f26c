// Bindings of the spec module: load / parse a workspace + task file. Thin: the Python side
// reads shapes from Spec.to_json() (the normalised input schema, docs/spec_format.md).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "mvltl/spec/option_ranges.hpp"
#include "mvltl/spec/spec.hpp"

namespace py = pybind11;
using namespace mvltl::spec;

namespace {
std::vector<double> coords(const mvltl::geometry::Point& p, int dimension) {
  return std::vector<double>(p.data(), p.data() + dimension);
}
}  // namespace

void bind_spec(py::module_& m) {
  static py::exception<SpecError> spec_error(m, "SpecError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SpecError& e) {
      py::object err = py::reinterpret_borrow<py::object>(spec_error.ptr())(py::str(e.what()));
      err.attr("file") = e.file();
      err.attr("key_path") = e.key_path();
      err.attr("problem") = e.problem();
      err.attr("line") = e.line();
      err.attr("column") = e.column();
      PyErr_SetObject(spec_error.ptr(), err.ptr());
    }
  });

  py::class_<Spec>(m, "Spec",
                   "A validated workspace + task (load_spec / parse_spec). Shapes: json.loads(spec.to_json()).")
      .def("to_json", [](const Spec& s, int indent) { return spec_to_json(s, indent); }, py::arg("indent") = 2,
           "Normalised JSON in the input schema (every default written out); parse_spec() reads it back.")
      .def_readonly("source", &Spec::source, "File name used in messages.")
      .def_readonly("description", &Spec::description)
      .def_readonly("task", &Spec::task, "The LTL formula as written.")
      .def_property_readonly("dimension", [](const Spec& s) { return s.workspace.dimension; }, "2 or 3.")
      .def_property_readonly("aps", &Spec::defined_aps,
                             "APs the workspace defines: regions (with the start label), then the obstacle label.")
      .def_property_readonly("start", [](const Spec& s) { return coords(s.start, s.workspace.dimension); },
                             "Start coordinates (a region's centre when `start:` names a region).")
      .def_property_readonly("start_region", [](const Spec& s) { return s.start_region; },
                             "The region `start:` names, or None.")
      .def_property_readonly("start_label",
                             [](const Spec& s) -> py::object {
                               if (!s.start_label) return py::none();
                               return py::make_tuple(s.start_label->name, s.start_label->radius);
                             },
                             "(name, radius) of the AP bound to a ball around the start, or None.")
      .def_property_readonly("bounds",
                             [](const Spec& s) {
                               std::vector<std::pair<double, double>> out;
                               for (int i = 0; i < s.workspace.dimension; ++i)
                                 out.emplace_back(s.workspace.bounds.min[i], s.workspace.bounds.max[i]);
                               return out;
                             },
                             "[(min, max)] per axis.")
      .def_property_readonly("robot_radius", [](const Spec& s) { return s.workspace.robot_radius; })
      .def_property_readonly("fingerprint", &world_fingerprint,
                             "world_fingerprint: 16 hex digits of the world (bounds, obstacles, regions, start, start "
                             "label); plans record it in provenance.world.")
      .def_property_readonly("obstacle_label", [](const Spec& s) { return s.workspace.obstacle_label; })
      .def("__eq__", [](const Spec& a, const Spec& b) { return a == b; }, py::arg("other"),
           "Content equality (ignores the file name).")
      .def("__repr__",
           [](const Spec& s) {
             return "<mvltl.Spec " + s.source + ": " + std::to_string(s.workspace.dimension) + "D, " +
                    std::to_string(s.workspace.obstacles.size()) + " obstacles, " +
                    std::to_string(s.workspace.regions.size()) + " regions>";
           })
      .def(py::pickle([](const Spec& s) { return py::make_tuple(spec_to_json(s, -1), s.source); },
                      [](const py::tuple& t) {
                        if (t.size() != 2) throw std::runtime_error("bad Spec pickle");
                        return parse_spec(t[0].cast<std::string>(), t[1].cast<std::string>());
                      }));

  m.def("load_spec", &load_spec, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
        "Read and validate a spec file (YAML or JSON). Raises SpecError (a ValueError) naming the file, key and problem.");
  m.def("read_input_file", &read_input_file, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
        "The UTF-8 text of an input file; SpecError for a missing file, a directory, more than "
        "MAX_INPUT_BYTES or bytes that are not UTF-8.");
  m.def("formula_error_text", &formula_error_text, py::arg("formula"), py::arg("column"), py::arg("message"),
        "'malformed formula at column C: MESSAGE' (with a hint for a non-ASCII operator), the formula and a caret.");
  m.def("check_planner_options",
        &check_planner_options, py::arg("spec"),
        "Raises ValueError naming the first planner option of `spec` out of its documented range.");
  // The planner option table as data: key -> dict of its range (min, max, min_open, integer,
  // inf_allowed), the range in words (text) and what it is (what).
  py::dict ranges;
  for (const OptionRange& r : planner_option_ranges())
    ranges[py::str(std::string(r.key))] =
        py::dict(py::arg("min") = r.min, py::arg("max") = r.max, py::arg("min_open") = r.min_open,
                 py::arg("integer") = r.integer, py::arg("inf_allowed") = r.inf_allowed,
                 py::arg("text") = range_text(r), py::arg("what") = std::string(r.what));
  m.attr("PLANNER_OPTION_RANGES") = ranges;
  m.attr("MAX_MAGNITUDE") = kMaxMagnitude;
  m.attr("MAX_INPUT_BYTES") = kMaxInputBytes;
  m.def("parse_spec", &parse_spec, py::arg("text"), py::arg("source_name") = "<string>",
        py::call_guard<py::gil_scoped_release>(), "Same as load_spec for text; source_name is used in messages.");
}
