#pragma once
/// \file io.hpp
/// Automaton formats: HOA v1 (read and write), DOT, Promela never-claim, JSON.
#include <stdexcept>
#include <string>

#include "mvltl/automata/buchi.hpp"

namespace mvltl::automata {

/// A malformed or unsupported HOA file; the message names the line and the problem.
class HoaError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// HOA v1 with `Acceptance: 1 Inf(0)`: state-based marks (`State: 0 {0}`) when the
/// automaton is state-based, transition marks otherwise. Readable by Spot's tools.
std::string to_hoa(const Buchi& a);
/// Reads one HOA v1 automaton with Büchi acceptance (`Inf(0)`, or `t`: all accepting),
/// explicit labels, one initial state; state marks become marks on the state's edges.
Buchi from_hoa(const std::string& text);

std::string to_dot(const Buchi& a);
/// Promela never claim (SPIN); state-based by construction (converts when needed).
std::string to_never(const Buchi& a);
/// JSON: {"aps", "num_states", "num_edges", "initial", "acceptance", "accepting_states",
/// "edges": [{"src","dst","guard","accepting","cubes":[{"pos":[..],"neg":[..]}]}],
/// "distance_to_acceptance"} (docs/formats.md).
std::string to_json(const Buchi& a);

}  // namespace mvltl::automata
