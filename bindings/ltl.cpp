// Bindings of the ltl module: parse, print, simplify. Thin: no logic lives here.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "mvltl/ltl/parser.hpp"
#include "mvltl/ltl/printer.hpp"
#include "mvltl/ltl/simplify.hpp"

namespace py = pybind11;
using namespace mvltl::ltl;

namespace {
// Python handle of a hash-consed formula (the node itself lives forever in the intern table).
struct PyFormula {
  Formula f;
};
}  // namespace

void bind_ltl(py::module_& m) {
  static py::exception<ParseError> syntax_error(m, "LtlSyntaxError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ParseError& e) {
      py::object err = py::reinterpret_borrow<py::object>(syntax_error.ptr())(py::str(e.what()));
      err.attr("column") = e.column();
      err.attr("message") = e.message();
      PyErr_SetObject(syntax_error.ptr(), err.ptr());
    }
  });

  py::class_<PyFormula>(m, "Formula", "An LTL formula (hash-consed: equal formulas are the same object in C++).")
      .def("__str__", [](const PyFormula& p) { return to_string(p.f); })
      .def("__repr__", [](const PyFormula& p) { return "mvltl.Formula(" + py::repr(py::str(to_string(p.f))).cast<std::string>() + ")"; })
      .def("__eq__", [](const PyFormula& a, const PyFormula& b) { return a.f == b.f; }, py::arg("other"))
      .def("__hash__", [](const PyFormula& p) { return p.f->id; })
      .def("to_spin", [](const PyFormula& p) { return to_spin_string(p.f); }, "The formula in SPIN/LTL2BA syntax.")
      .def_property_readonly("size", [](const PyFormula& p) { return p.f->size; }, "Number of nodes of the syntax tree.")
      .def_property_readonly("aps", [](const PyFormula& p) { return atomic_propositions(p.f); },
                             "Sorted atomic proposition names.")
      .def_property_readonly("is_eventual", [](const PyFormula& p) { return p.f->eventual; }, "f == F f syntactically.")
      .def_property_readonly("is_universal", [](const PyFormula& p) { return p.f->universal; }, "f == G f syntactically.");

  m.def("parse_formula", [](const std::string& text) { return PyFormula{parse(text)}; }, py::arg("text"),
        "Parse an LTL formula (Spot or SPIN syntax). Raises LtlSyntaxError (a ValueError) with .column.");
  m.def("simplify_formula", [](const std::string& text) { return to_string(simplify(parse(text))); }, py::arg("text"),
        "The simplified negation-normal form the translator starts from, as text.");
  m.def("nnf_formula", [](const std::string& text) { return to_string(nnf(parse(text))); }, py::arg("text"),
        "The negation normal form of a formula, as text.");
}
