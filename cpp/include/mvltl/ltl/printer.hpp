#pragma once
/// \file printer.hpp
/// Formula → text. Spot syntax with the fewest parentheses that re-parse to the same
/// formula under parser.hpp's precedence (`parse(to_string(f)) == f`).
#include <string>

#include "mvltl/ltl/formula.hpp"

namespace mvltl::ltl {

std::string to_string(Formula f);
/// SPIN/LTL2BA syntax (`[] <> && || !`); W and M are expanded since SPIN lacks them.
std::string to_spin_string(Formula f);
/// An AP name as it must be written in a formula (quoted when it is not a plain identifier).
std::string quote_ap(const std::string& name);

}  // namespace mvltl::ltl
