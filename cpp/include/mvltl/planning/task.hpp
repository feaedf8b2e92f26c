#pragma once
/// \file task.hpp
/// Which automaton a planning call uses (request.hpp makes the whole call).
#include <functional>
#include <optional>
#include <string>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/spec/spec.hpp"

namespace mvltl::planning {

/// The automaton to plan with: the HOA automaton `nba_hoa` (text) when given, else the
/// formula `task` when given, else spec.task. `task` (or the HOA's name) replaces spec.task
/// (so that the spec records what was planned for). Checks that the spec defines every AP the
/// automaton reads. The translation runs under the planner's time limit
/// (spec.planner.time_limit, when set: a formula that takes longer to translate stops with
/// automata::TranslationLimit instead of delaying the planner's start past it) and polls
/// `stop` (true: it stops, TranslationLimit "interrupted"). Throws automata::HoaError,
/// ltl::ParseError, spec::SpecError, automata::TranslationLimit, std::invalid_argument (both
/// given, > 64 APs).
automata::Buchi task_automaton(spec::Spec& spec, const std::optional<std::string>& task = std::nullopt,
                               const std::optional<std::string>& nba_hoa = std::nullopt,
                               const std::function<bool()>& stop = {});

}  // namespace mvltl::planning
