#pragma once
/// \file plan_json.hpp
/// The plan JSON of DESIGN.md ("Plan"), documented in docs/formats.md. Stable field names.
#include <string>

#include "mvltl/planning/plan.hpp"
#include "mvltl/spec/spec.hpp"

namespace mvltl::planning {

/// `dimension` trims points to 2 or 3 coordinates.
std::string plan_to_json(const Plan& plan, int dimension, int indent = 2);

/// The provenance of a plan made in `spec` (after task_automaton set spec.task) for the task
/// given by `task_from`: "spec", "task" or "automaton" (see Provenance).
Provenance provenance_for(const spec::Spec& spec, const std::string& task_from);

}  // namespace mvltl::planning
