#include "mvltl/automata/buchi.hpp"

#include <algorithm>
#include <stdexcept>

namespace mvltl::automata {

Buchi::Buchi(std::vector<std::string> aps, int num_states, State initial)
    : aps_(std::move(aps)), num_states_(num_states), initial_(initial),
      out_(static_cast<std::size_t>(num_states)) {
  if (aps_.size() > static_cast<std::size_t>(kMaxAps))
    throw std::invalid_argument("at most 64 atomic propositions are supported, got " + std::to_string(aps_.size()));
  if (num_states < 1 || initial < 0 || initial >= num_states)
    throw std::invalid_argument("a Buchi automaton needs at least one state and a valid initial state");
}

int Buchi::ap_index(const std::string& name) const {
  auto it = std::find(aps_.begin(), aps_.end(), name);
  return it == aps_.end() ? -1 : static_cast<int>(it - aps_.begin());
}

Letter Buchi::letter(const std::vector<std::string>& true_aps) const {
  Letter s = 0;
  for (const auto& n : true_aps)
    if (int i = ap_index(n); i >= 0) s |= Letter{1} << i;
  return s;
}

bool Buchi::is_state_based() const {
  for (State q = 0; q < num_states_; ++q) {
    const auto& o = out(q);
    for (int e : o)
      if (edges_[static_cast<std::size_t>(e)].accepting != edges_[static_cast<std::size_t>(o[0])].accepting) return false;
  }
  return true;
}

std::vector<State> Buchi::accepting_states() const {
  std::vector<State> f;
  for (State q = 0; q < num_states_; ++q) {
    const auto& o = out(q);
    if (!o.empty() && std::all_of(o.begin(), o.end(), [&](int e) { return edges_[static_cast<std::size_t>(e)].accepting; }))
      f.push_back(q);
  }
  return f;
}

void Buchi::add_edge(State src, State dst, const Guard& guard, bool accepting) {
  if (src < 0 || src >= num_states_ || dst < 0 || dst >= num_states_)
    throw std::invalid_argument("edge " + std::to_string(src) + " -> " + std::to_string(dst) + ": no such state");
  if (guard.is_false()) return;
  for (int e : out(src)) {
    Edge& ed = edges_[static_cast<std::size_t>(e)];
    if (ed.dst == dst && ed.accepting == accepting) {
      ed.guard = ed.guard | guard;
      return;
    }
  }
  out_[static_cast<std::size_t>(src)].push_back(static_cast<int>(edges_.size()));
  edges_.push_back(Edge{src, dst, guard, accepting});
}

State Buchi::add_state() {
  out_.emplace_back();
  return num_states_++;
}

}  // namespace mvltl::automata
