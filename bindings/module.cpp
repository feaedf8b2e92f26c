// The private extension module mvltl._core; python/mvltl re-exports it. One file per area.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_ltl(py::module_& m);
void bind_automata(py::module_& m);
void bind_spec(py::module_& m);
void bind_geometry(py::module_& m);
void bind_planning(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "mvltl C++ engine (private; import mvltl instead)";
  bind_ltl(m);
  bind_automata(m);
  bind_spec(m);
  bind_geometry(m);
  bind_planning(m);
}
