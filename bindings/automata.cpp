// Bindings of the automata module: translate, the Buchi type and its formats. Thin.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <exception>
#include <optional>
#include <set>

#include "mvltl/automata/analysis.hpp"
#include "mvltl/automata/io.hpp"
#include "mvltl/automata/reduce.hpp"
#include "mvltl/automata/translate.hpp"
#include "interrupt.hpp"

namespace py = pybind11;
using namespace mvltl::automata;

namespace {
// What Python sees of an edge: the guard as text (the Guard type stays in C++).
struct EdgeView {
  State src, dst;
  std::string guard;
  bool accepting;
  std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> cubes;
};
std::vector<EdgeView> edge_views(const Buchi& a) {
  std::vector<EdgeView> out;
  for (const Edge& e : a.edges()) {
    EdgeView v{e.src, e.dst, e.guard.to_string(a.aps()), e.accepting, {}};
    for (const Cube& c : e.guard.cubes()) {
      std::vector<std::string> pos, neg;
      for (std::size_t i = 0; i < a.aps().size(); ++i) {
        if (c.pos >> i & 1) pos.push_back(a.aps()[i]);
        if (c.neg >> i & 1) neg.push_back(a.aps()[i]);
      }
      v.cubes.emplace_back(pos, neg);
    }
    out.push_back(std::move(v));
  }
  return out;
}
using Word = std::vector<std::vector<std::string>>;
std::vector<Letter> letters(const Buchi& a, const Word& w) {
  std::vector<Letter> out;
  for (const auto& s : w) out.push_back(a.letter(s));
  return out;
}
}  // namespace

void bind_automata(py::module_& m) {
  py::class_<EdgeView>(m, "Edge", "A transition: src --guard--> dst, accepting or not.")
      .def_readonly("src", &EdgeView::src)
      .def_readonly("dst", &EdgeView::dst)
      .def_readonly("guard", &EdgeView::guard, "Spot syntax, e.g. 'g1 & !o | g2'; 'true' / 'false'.")
      .def_readonly("accepting", &EdgeView::accepting)
      .def_readonly("cubes", &EdgeView::cubes, "The guard's DNF: list of (true APs, false APs).")
      .def("__repr__", [](const EdgeView& e) {
        return "Edge(" + std::to_string(e.src) + " -> " + std::to_string(e.dst) + ", '" + e.guard + "'" +
               (e.accepting ? ", accepting" : "") + ")";
      });

  py::class_<Buchi>(m, "Buchi",
                    "A Buchi automaton with accepting transitions (state-based when is_state_based).")
      .def_property_readonly("num_states", &Buchi::num_states)
      .def_property_readonly("num_edges", &Buchi::num_edges, "Distinct (src, dst, accepting) edges.")
      .def_property_readonly("initial", &Buchi::initial)
      .def_property_readonly("aps", &Buchi::aps, "AP names; AP i is bit i of a letter.")
      .def_property_readonly("name", &Buchi::name)
      .def_property_readonly("is_state_based", &Buchi::is_state_based)
      .def_property_readonly("accepting", &Buchi::accepting_states,
                             "States all of whose outgoing edges accept (the accepting states F when state-based).")
      .def_property_readonly("edges", &edge_views)
      .def_property_readonly("distance_to_acceptance", &distance_to_acceptance,
                             "Per state: fewest transitions to the source of an accepting edge on a cycle (-1: none).")
      .def("accepts_lasso",
           [](const Buchi& a, const Word& prefix, const Word& cycle) {
             return accepts_lasso(a, letters(a, prefix), letters(a, cycle));
           },
           py::arg("prefix"), py::arg("cycle"), py::call_guard<py::gil_scoped_release>(),
           "Accepts prefix + cycle^omega? Letters are collections of true AP names; unknown names are ignored.")
      .def("violation",
           [](const Buchi& a, const std::vector<std::string>& label, State q, State q2) {
             const int d = violation(a, a.letter(label), q, q2);
             if (d < 0) throw std::invalid_argument("no edge " + std::to_string(q) + " -> " + std::to_string(q2));
             return d;
           },
           py::arg("label"), py::arg("q"), py::arg("q2"),
           "D_V(label, q -> q2): fewest AP flips that make `label` enable an edge q -> q2 (paper Def. 5).")
      .def("to_hoa", &to_hoa, "HOA v1 text.")
      .def("to_dot", &to_dot, "Graphviz DOT text.")
      .def("to_never", &to_never, "Promela never claim.")
      .def("to_json", &to_json, "JSON text (docs/formats.md).")
      .def("to_state_based", &to_state_based, "Equivalent automaton with accepting states.")
      .def_static("from_hoa", &from_hoa, py::arg("text"), "Read an HOA v1 Buchi automaton (raises ValueError).")
      .def("__repr__", [](const Buchi& a) {
        return "<mvltl.Buchi " + std::to_string(a.num_states()) + " states, " + std::to_string(a.num_edges()) + " edges>";
      });

  static py::exception<TranslationLimit> limit_error(m, "TranslationLimitError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const TranslationLimit& e) {
      py::object err = py::reinterpret_borrow<py::object>(limit_error.ptr())(py::str(e.what()));
      err.attr("limit") = e.limit();
      PyErr_SetObject(limit_error.ptr(), err.ptr());
    }
  });
  const TranslateOptions defaults;
  m.def("translate",
        [](const std::string& formula, bool state_based, bool simplify, int max_states, long max_edges,
           double time_limit) {
          TranslateOptions o;
          o.state_based = state_based;
          o.simplify = simplify;
          o.max_states = max_states;
          o.max_edges = max_edges;
          o.time_limit = time_limit;
          mvltl_bindings::Interrupt interrupt;  // Ctrl-C stops the translation
          o.stop = [&interrupt] { return interrupt(); };
          std::optional<Buchi> nba;
          std::exception_ptr failure;
          {
            py::gil_scoped_release release;
            try {
              nba = translate(formula, o);
            } catch (...) {
              failure = std::current_exception();
            }
          }
          interrupt.rethrow();  // KeyboardInterrupt rather than the "interrupted" limit
          if (failure) std::rethrow_exception(failure);
          return std::move(*nba);
        },
        py::arg("formula"), py::kw_only(), py::arg("state_based") = false, py::arg("simplify") = true,
        py::arg("max_states") = defaults.max_states, py::arg("max_edges") = defaults.max_edges,
        py::arg("time_limit") = defaults.time_limit,
        "Translate an LTL formula to a Buchi automaton (raises LtlSyntaxError on a malformed formula,\n"
        "TranslationLimitError, with the option's name in `limit`, when an automaton of the translation\n"
        "exceeds max_states states or max_edges edges or it runs time_limit seconds; 0: no limit). The GIL is\n"
        "released; Ctrl-C stops it (KeyboardInterrupt).");
}
