#pragma once
/// \file plan_json.hpp
/// The plan JSON of DESIGN.md ("Plan"), documented in docs/formats.md. Stable field names.
#include <string>

#include "mvltl/planning/plan.hpp"

namespace mvltl::planning {

/// `dimension` trims points to 2 or 3 coordinates.
std::string plan_to_json(const Plan& plan, int dimension, int indent = 2);

}  // namespace mvltl::planning
