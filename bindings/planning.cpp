// Bindings of the planning module: one call, plan(), returning the plan JSON text (the
// Python layer, mvltl.planning, wraps it). The call itself is planning::PlanSetup; here only
// the GIL, Ctrl-C, the progress callback and the exceptions.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "interrupt.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/planning/decompose.hpp"
#include "mvltl/planning/plan_json.hpp"
#include "mvltl/planning/request.hpp"
#include "mvltl/planning/tlrrt.hpp"
#include "mvltl/spec/spec.hpp"

namespace py = pybind11;
namespace pl = mvltl::planning;
namespace sp = mvltl::spec;

namespace {

constexpr auto kProgressPeriod = std::chrono::milliseconds(100);

}  // namespace

void bind_planning(py::module_& m) {
  // PlannerOptions::max_automaton_states exceeded: a ValueError (bad input) with the limit's
  // key, the size and the bound as attributes.
  static py::exception<pl::PlannerLimit> planner_limit(m, "PlannerLimitError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pl::PlannerLimit& e) {
      py::object err = py::reinterpret_borrow<py::object>(planner_limit.ptr())(py::str(e.what()));
      err.attr("limit") = e.limit();
      err.attr("size") = e.size();
      err.attr("bound") = e.bound();
      PyErr_SetObject(planner_limit.ptr(), err.ptr());
    }
  });
  m.attr("HOP_LENGTH") = pl::kHopLength;
  m.def(
      "is_hop",
      [](std::string part, double length, std::vector<std::string> goal_label, std::optional<std::string> before_part,
         std::vector<std::string> before_goal_label) {
        const pl::HopFacts segment{std::move(part), length, std::move(goal_label)};
        if (!before_part) return pl::is_hop(segment, nullptr);
        const pl::HopFacts before{std::move(*before_part), 0.0, std::move(before_goal_label)};
        return pl::is_hop(segment, &before);
      },
      py::arg("part"), py::arg("length"), py::arg("goal_label"), py::kw_only(), py::arg("before_part") = py::none(),
      py::arg("before_goal_label") = std::vector<std::string>{},
      "Whether a segment (its part, path length and goal label APs) is a hop after the segment before it "
      "(before_part None: the plan's first): at most HOP_LENGTH long, in the same part, with the same goal "
      "label. No policy is trained for a hop.");
  m.def(
      "plan",
      [](const sp::Spec& spec, std::optional<std::string> task, std::optional<std::string> nba_hoa,
         std::optional<std::uint64_t> seed, std::optional<std::int64_t> iterations, std::optional<double> time_limit,
         std::optional<bool> relax, std::optional<double> beta, std::optional<double> step,
         std::optional<bool> certify, std::optional<py::function> progress) {
        pl::PlanRequest request;
        request.seed = seed, request.iterations = iterations, request.time_limit = time_limit;
        request.relax = relax, request.beta = beta, request.step = step, request.certify = certify;
        request.task = std::move(task), request.nba_hoa = std::move(nba_hoa);
        pl::PlanSetup setup(spec, std::move(request));
        const std::int64_t budget = setup.spec().planner.iterations;

        std::string json;
        std::exception_ptr callback_error;
        {
          py::gil_scoped_release release;
          // Ctrl-C while translating (a signal, or the progress callback asking to stop before
          // there is any plan): the translation stops and KeyboardInterrupt is raised below.
          mvltl_bindings::Interrupt interrupt([&] { return progress && py::bool_((*progress)(0, budget, false)); });
          try {
            setup.setup([&interrupt] { return interrupt(); });
          } catch (const mvltl::automata::TranslationLimit&) {
            if (!interrupt.raised()) throw;
          }
          if (interrupt.raised()) {
            py::gil_scoped_acquire gil;
            interrupt.rethrow();
          }
          // Progress and Ctrl-C: at most every kProgressPeriod, with the GIL. An exception in
          // the callback (KeyboardInterrupt included) stops the planner and is re-raised.
          std::atomic<bool> stop_flag{false};
          auto last = std::chrono::steady_clock::now() - kProgressPeriod;
          pl::Progress on_progress = [&](std::int64_t done, std::int64_t total, bool solved) {
            if (stop_flag.load()) return;
            const auto now = std::chrono::steady_clock::now();
            if (done < total && now - last < kProgressPeriod) return;
            last = now;
            py::gil_scoped_acquire gil;
            try {
              if (PyErr_CheckSignals() != 0) throw py::error_already_set();
              // A true result asks to stop: the plan found so far is returned (mvltl plan's Ctrl-C).
              if (progress && py::bool_((*progress)(done, total, solved))) stop_flag.store(true);
            } catch (...) {
              callback_error = std::current_exception();
              stop_flag.store(true);
            }
          };
          // The planner adds the time limit itself.
          pl::Termination stop([&] { return stop_flag.load(std::memory_order_relaxed); });
          const pl::Plan plan = setup.solve(stop, on_progress);
          if (!callback_error) json = pl::plan_to_json(plan, setup.spec().workspace.dimension);
        }
        if (callback_error) std::rethrow_exception(callback_error);
        return json;
      },
      py::arg("spec"), py::kw_only(), py::arg("task") = py::none(), py::arg("nba_hoa") = py::none(),
      py::arg("seed") = py::none(), py::arg("iterations") = py::none(), py::arg("time_limit") = py::none(),
      py::arg("relax") = py::none(), py::arg("beta") = py::none(), py::arg("step") = py::none(),
      py::arg("certify") = py::none(), py::arg("progress") = py::none(),
      "Minimum-violation TL-RRT* on `spec`; returns the plan JSON text (docs/formats.md). Keyword options "
      "override the spec's planner keys (beta > 0, or inf: lexicographic); task / nba_hoa (HOA text) replace its task. "
      "progress(done, budget, solved) is called about 10 times a second; when it returns true, planning stops and "
      "the best plan so far is returned. The GIL is released while planning. "
      "Raises SpecError / LtlSyntaxError / ValueError on bad input, PlannerLimitError (a ValueError) when the "
      "automaton has more states than the planner option max_automaton_states.");
}
