// The automaton of a planning call (see task.hpp).
#include "mvltl/planning/task.hpp"

#include <stdexcept>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/ltl/parser.hpp"

namespace mvltl::planning {

automata::Buchi task_automaton(spec::Spec& spec, const std::optional<std::string>& task,
                               const std::optional<std::string>& nba_hoa, const std::function<bool()>& stop) {
  if (task && nba_hoa) throw std::invalid_argument("a task formula and an automaton exclude each other");
  if (nba_hoa) {
    automata::Buchi nba = automata::from_hoa(*nba_hoa);
    spec::check_task_aps(spec, nba.aps());
    spec.task = nba.name();  // the formula the automaton came from, if its HOA names it
    spec.task_line = spec.task_column = 0;
    return nba;
  }
  if (task) {
    spec.task = *task;
    spec.task_line = spec.task_column = 0;
  }
  const ltl::Formula f = ltl::parse(spec.task);
  spec::check_task_aps(spec, ltl::atomic_propositions(f));
  automata::TranslateOptions options;
  if (spec.planner.time_limit && *spec.planner.time_limit > 0) options.time_limit = *spec.planner.time_limit;
  options.stop = stop;
  return automata::translate(f, options);
}

}  // namespace mvltl::planning
