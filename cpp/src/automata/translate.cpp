#include "mvltl/automata/translate.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <optional>
#include <unordered_map>

#include "generalized.hpp"
#include "mvltl/automata/analysis.hpp"
#include "mvltl/automata/reduce.hpp"
#include "mvltl/automata/wdba.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/ltl/printer.hpp"
#include "mvltl/ltl/simplify.hpp"

namespace mvltl::automata {
namespace {

using ltl::Formula;
using ltl::Op;
using detail::GEdge;
using detail::Generalized;

// ---------------------------------------------------------------------------
// The budget of TranslateOptions: checked as the automata grow.
class Budget {
 public:
  explicit Budget(const TranslateOptions& o) : o_(o), start_(Clock::now()) {}

  void states(std::size_t n, const char* stage) const {
    if (o_.max_states > 0 && n > static_cast<std::size_t>(o_.max_states))
      throw TranslationLimit("max_states", std::string("translation stopped: ") + stage + " has more than max_states = " +
                                               std::to_string(o_.max_states) + " states");
  }
  void edges(std::size_t n, const char* stage) const {
    if (o_.max_edges > 0 && n > static_cast<std::size_t>(o_.max_edges))
      throw TranslationLimit("max_edges", std::string("translation stopped: ") + stage + " has more than max_edges = " +
                                              std::to_string(o_.max_edges) + " edges");
    if (o_.time_limit > 0 && std::chrono::duration<double>(Clock::now() - start_).count() > o_.time_limit) {
      std::string limit = std::to_string(o_.time_limit);
      limit.erase(limit.find_last_not_of('0') + 1);
      if (limit.back() == '.') limit.pop_back();
      throw TranslationLimit("time_limit", std::string("translation stopped: time_limit = ") + limit +
                                               " s reached while building " + stage);
    }
  }

 private:
  using Clock = std::chrono::steady_clock;
  const TranslateOptions& o_;
  Clock::time_point start_;
};

// ---------------------------------------------------------------------------
// Tableau terms (Couvreur 1999, in the style of Spot's ltl2tgba_fm).
// A term is one disjunct of a state's expansion: on a letter of `guard`, go to `next`.
// Acceptance: eventuality ev is fulfilled on the letters of acc[ev] (absent: all of `guard`);
// a postponed eventuality has an empty condition.
struct AccCond {
  Formula ev;
  Guard cond;  // ⊆ guard
};

struct Term {
  Guard guard;
  Formula next;
  std::vector<AccCond> acc;  // sorted by ltl::precedes on ev; only conditions smaller than `guard`
};
using Terms = std::vector<Term>;

const Guard& cond_of(const Term& t, Formula ev) {
  for (const AccCond& a : t.acc)
    if (a.ev == ev) return a.cond;
  return t.guard;
}

std::vector<Formula> evs_of(const Term& a, const Term& b) {
  std::vector<Formula> evs;
  for (const AccCond& c : a.acc) evs.push_back(c.ev);
  for (const AccCond& c : b.acc) evs.push_back(c.ev);
  std::sort(evs.begin(), evs.end(), ltl::Precedes());
  evs.erase(std::unique(evs.begin(), evs.end()), evs.end());
  return evs;
}

class Tableau {
 public:
  Tableau(const std::vector<std::string>& aps, const Budget& budget) : budget_(budget) {
    for (std::size_t i = 0; i < aps.size(); ++i) ap_index_[aps[i]] = static_cast<int>(i);
  }

  const Terms& expand(Formula f) {
    if (auto it = cache_.find(f); it != cache_.end()) return it->second;
    Terms t = expand_uncached(f);
    return cache_.emplace(f, std::move(t)).first->second;
  }

 private:
  const Budget& budget_;
  std::unordered_map<std::string, int> ap_index_;
  std::unordered_map<Formula, Terms> cache_;
  std::map<std::pair<std::uint32_t, std::uint32_t>, Formula> conj_cache_;

  // The state reached by taking both terms: the simplified conjunction of their obligations.
  Formula conj(Formula a, Formula b) {
    if (a->op == Op::True) return b;
    if (b->op == Op::True) return a;
    auto key = std::minmax(a->id, b->id);
    if (auto it = conj_cache_.find(key); it != conj_cache_.end()) return it->second;
    Formula r = ltl::simplify_state(ltl::mk_and(a, b));
    conj_cache_.emplace(key, r);
    return r;
  }

  // Next states go through ltl::simplify_state, not ltl::simplify: see simplify.hpp for
  // why a conjunct holding an eventuality must not be dropped for being implied.

  static Term single(Guard g, Formula next) { return Term{std::move(g), next, {}}; }
  static Term postponed(Formula self) {
    return Term{Guard::truth(), self, {AccCond{self, Guard::falsity()}}};
  }

  Terms product(const Terms& as, const Terms& bs) {
    Terms out;
    for (const Term& a : as)
      for (const Term& b : bs) {
        Guard g = a.guard & b.guard;
        if (g.is_false()) continue;
        Formula next = conj(a.next, b.next);
        if (next->op == Op::False) continue;
        Term t{g, next, {}};
        for (Formula ev : evs_of(a, b)) {
          Guard c = cond_of(a, ev) & cond_of(b, ev);
          if (!g.implies(c)) t.acc.push_back(AccCond{ev, std::move(c)});
        }
        out.push_back(std::move(t));
        budget_.edges(out.size(), "a tableau expansion");
      }
    simplify_terms(out);
    return out;
  }

  // On the letters both terms share, does `lo` never offer a set that `hi` does not?
  static bool dominated(const Term& lo, const Term& hi) {
    for (Formula ev : evs_of(lo, hi))
      if (!(cond_of(lo, ev) & hi.guard).implies(cond_of(hi, ev))) return false;
    return true;
  }

  // Merges terms with the same next state when that loses no run: their guards are
  // disjoint, or one dominates the other on the shared letters (then the merged
  // acceptance, the union of both, is exactly the best choice per letter).
  static void merge(Terms& ts) {
    if (ts.size() < 2) return;
    std::stable_sort(ts.begin(), ts.end(), [](const Term& a, const Term& b) { return ltl::precedes(a.next, b.next); });
    Terms out;
    for (std::size_t i = 0; i < ts.size();) {
      std::size_t j = i;
      while (j < ts.size() && ts[j].next == ts[i].next) ++j;
      Terms group(std::make_move_iterator(ts.begin() + static_cast<long>(i)),
                  std::make_move_iterator(ts.begin() + static_cast<long>(j)));
      bool changed = true;
      while (changed && group.size() > 1) {
        changed = false;
        for (std::size_t x = 0; x < group.size() && !changed; ++x)
          for (std::size_t y = x + 1; y < group.size() && !changed; ++y) {
            const Term& a = group[x];
            const Term& b = group[y];
            if (a.guard.intersects(b.guard) && !dominated(a, b) && !dominated(b, a)) continue;
            Term m{a.guard | b.guard, a.next, {}};
            for (Formula ev : evs_of(a, b)) {
              Guard c = cond_of(a, ev) | cond_of(b, ev);
              if (!m.guard.implies(c)) m.acc.push_back(AccCond{ev, std::move(c)});
            }
            group[x] = std::move(m);
            group.erase(group.begin() + static_cast<long>(y));
            changed = true;
          }
      }
      for (Term& t : group) out.push_back(std::move(t));
      i = j;
    }
    ts.swap(out);
  }

  // The conjuncts of a next state, as sorted intern ids (a key for subset tests only).
  static std::vector<std::uint32_t> conjunct_ids(Formula n) {
    std::vector<std::uint32_t> ids;
    if (n->op == Op::And)
      for (Formula k : n->kids) ids.push_back(k->id);
    else if (n->op != Op::True)
      ids.push_back(n->id);
    std::sort(ids.begin(), ids.end());
    return ids;
  }

  // Absorption, x | (x & y) = x, on the expansion read as a Boolean formula over the letters,
  // the next-state conjuncts and the acceptance sets (Spot's ltl2tgba_fm gets it for free from
  // its BDD encoding): on the letters of `hi`, a term `lo` whose next state has all of hi's
  // conjuncts and more, and that fulfils no set hi does not, adds no run. Those letters are
  // removed from lo's guard (lo is dropped when none is left). Each step keeps the expansion
  // equivalent, so the order does not matter for correctness. Without it, `G(!y | X n) & ...`
  // keeps the successor n on the !y letters too and kr-nlogn's tableau has 70 times Spot's
  // states. A restriction that would more than double a guard's cubes is left out.
  static bool absorb(Terms& ts) {
    if (ts.size() < 2) return false;
    std::vector<std::vector<std::uint32_t>> ids;
    ids.reserve(ts.size());
    for (const Term& t : ts) ids.push_back(conjunct_ids(t.next));
    std::vector<bool> gone(ts.size(), false);
    bool changed = false;
    for (std::size_t l = 0; l < ts.size(); ++l)
      for (std::size_t h = 0; h < ts.size() && !gone[l]; ++h) {
        if (h == l || gone[h] || ts[h].next == ts[l].next) continue;
        if (ids[h].size() >= ids[l].size() || !std::includes(ids[l].begin(), ids[l].end(), ids[h].begin(), ids[h].end()))
          continue;
        Term& lo = ts[l];
        const Term& hi = ts[h];
        if (!lo.guard.intersects(hi.guard) || !dominated(lo, hi)) continue;
        if (lo.guard.implies(hi.guard)) {
          gone[l] = changed = true;
          break;
        }
        Guard rest = lo.guard & !hi.guard;
        if (rest.cubes().size() > 2 * lo.guard.cubes().size()) continue;
        lo.guard = std::move(rest);
        std::vector<AccCond> acc;
        for (AccCond& a : lo.acc) {
          Guard c = a.cond & lo.guard;
          if (!lo.guard.implies(c)) acc.push_back(AccCond{a.ev, std::move(c)});
        }
        lo.acc.swap(acc);
        changed = true;
      }
    if (!changed) return false;
    Terms out;
    for (std::size_t k = 0; k < ts.size(); ++k)
      if (!gone[k]) out.push_back(std::move(ts[k]));
    ts.swap(out);
    return true;
  }

  static void simplify_terms(Terms& ts) {
    merge(ts);
    if (absorb(ts)) merge(ts);
  }

  Terms fold_and(Terms acc, const std::vector<Formula>& kids) {
    // Children whose expansion keeps the next state fixed go first: merging then
    // happens at every step and GF-conjunctions stay one term.
    std::vector<Formula> order(kids);
    std::stable_sort(order.begin(), order.end(), [](Formula a, Formula b) {
      auto rank = [](Formula f) { return f->op == Op::G ? 0 : f->boolean ? 1 : 2; };
      return rank(a) < rank(b);
    });
    for (Formula k : order) {
      acc = product(acc, expand(k));
      if (acc.empty()) break;
    }
    return acc;
  }

  Terms concat(Terms a, const Terms& b) {
    a.insert(a.end(), b.begin(), b.end());
    simplify_terms(a);
    return a;
  }

  Terms expand_uncached(Formula f) {
    const Formula T = ltl::mk_true();
    switch (f->op) {
      case Op::True: return {single(Guard::truth(), T)};
      case Op::False: return {};
      case Op::Ap: return {single(Guard::literal(ap_index_.at(f->name), true), T)};
      case Op::Not: return {single(Guard::literal(ap_index_.at(f->kids[0]->name), false), T)};
      case Op::X: return {single(Guard::truth(), f->kids[0])};
      case Op::And: return fold_and({single(Guard::truth(), T)}, f->kids);
      case Op::Or: {
        Terms out;
        for (Formula k : f->kids) out = concat(std::move(out), expand(k));
        return out;
      }
      case Op::F:  // F a = a | X F a (postponed)
        return concat(expand(f->kids[0]), {postponed(f)});
      case Op::U:  // a U b = b | a & X(a U b) (postponed)
        return concat(expand(f->kids[1]), product(expand(f->kids[0]), {postponed(f)}));
      case Op::M:  // a M b = a & b | b & X(a M b) (postponed)
        return concat(expand(ltl::mk_and(f->kids[0], f->kids[1])), product(expand(f->kids[1]), {postponed(f)}));
      case Op::W:  // a W b = b | a & X(a W b)
        return concat(expand(f->kids[1]), product(expand(f->kids[0]), {single(Guard::truth(), f)}));
      case Op::R:  // a R b = b & (a | X(a R b))
        return product(expand(f->kids[1]), concat(expand(f->kids[0]), {single(Guard::truth(), f)}));
      case Op::G: {  // G a = a & X G a
        Terms self{single(Guard::truth(), f)};
        Formula a = f->kids[0];
        return a->op == Op::And ? fold_and(self, a->kids) : product(self, expand(a));
      }
      default: throw std::logic_error("translate: formula not in negation normal form");
    }
  }
};

Generalized build_tgba(Formula init, const std::vector<std::string>& aps, const Budget& budget) {
  Tableau tableau(aps, budget);
  std::size_t num_edges = 0;
  Generalized g;
  std::unordered_map<Formula, int> index;
  std::unordered_map<Formula, int> set_of;
  auto state_of = [&](Formula f) {
    auto [it, fresh] = index.emplace(f, static_cast<int>(g.states.size()));
    if (fresh) {
      g.states.push_back(f);
      g.edges.emplace_back();
      budget.states(g.states.size(), "the generalised automaton");
    }
    return it->second;
  };
  state_of(init);
  for (std::size_t s = 0; s < g.states.size(); ++s) {
    const Terms terms = tableau.expand(g.states[s]);  // copy: state_of may grow the cache
    for (const Term& t : terms) {
      GEdge e{state_of(t.next), t.guard, {}};
      for (const AccCond& a : t.acc) {
        auto [it, fresh] = set_of.emplace(a.ev, g.num_sets);
        if (fresh) ++g.num_sets;
        e.acc.emplace_back(it->second, a.cond);
      }
      g.edges[s].push_back(std::move(e));
      budget.edges(++num_edges, "the generalised automaton");
    }
  }
  return g;
}

// ---------------------------------------------------------------------------
// Degeneralisation (per SCC, level skipping).
struct SccInfo {
  std::vector<int> comp;
  std::vector<bool> accepting;
  std::vector<std::vector<int>> levels;  // the acceptance sets each accepting SCC must visit
};

SccInfo analyse_sccs(const Generalized& g, int order) {
  const int n = static_cast<int>(g.states.size());
  Buchi shape(std::vector<std::string>{}, n, 0);
  for (int s = 0; s < n; ++s)
    for (const GEdge& e : g.edges[static_cast<std::size_t>(s)]) shape.add_edge(s, e.dst, Guard::truth(), false);
  Sccs sccs = strongly_connected_components(shape);
  SccInfo info;
  info.comp = sccs.comp;
  info.accepting.assign(static_cast<std::size_t>(sccs.count), false);
  info.levels.assign(static_cast<std::size_t>(sccs.count), {});
  std::vector<bool> has_internal(static_cast<std::size_t>(sccs.count), false);
  std::vector<std::vector<bool>> relevant(static_cast<std::size_t>(sccs.count), std::vector<bool>(static_cast<std::size_t>(g.num_sets), false));
  std::vector<std::vector<bool>> seen(static_cast<std::size_t>(sccs.count), std::vector<bool>(static_cast<std::size_t>(g.num_sets), false));
  for (int s = 0; s < n; ++s)
    for (const GEdge& e : g.edges[static_cast<std::size_t>(s)]) {
      const auto c = static_cast<std::size_t>(info.comp[static_cast<std::size_t>(s)]);
      if (info.comp[static_cast<std::size_t>(e.dst)] != info.comp[static_cast<std::size_t>(s)]) continue;
      has_internal[c] = true;
      std::vector<bool> present(static_cast<std::size_t>(g.num_sets), false);
      for (const auto& [set, cond] : e.acc) {
        present[static_cast<std::size_t>(set)] = true;
        relevant[c][static_cast<std::size_t>(set)] = true;
        if (!cond.is_false()) seen[c][static_cast<std::size_t>(set)] = true;
      }
      for (int k = 0; k < g.num_sets; ++k)
        if (!present[static_cast<std::size_t>(k)]) seen[c][static_cast<std::size_t>(k)] = true;
    }
  for (std::size_t c = 0; c < static_cast<std::size_t>(sccs.count); ++c) {
    bool ok = has_internal[c];
    for (int k = 0; k < g.num_sets && ok; ++k) ok = seen[c][static_cast<std::size_t>(k)];
    info.accepting[c] = ok;
    if (ok)
      for (int k = 0; k < g.num_sets; ++k)
        if (relevant[c][static_cast<std::size_t>(k)]) info.levels[c].push_back(k);
    // order 2r (2r + 1): the sets' order (reversed), rotated left by r.
    auto& lv = info.levels[c];
    if (order % 2) std::reverse(lv.begin(), lv.end());
    if (!lv.empty()) std::rotate(lv.begin(), lv.begin() + static_cast<long>(static_cast<std::size_t>(order / 2) % lv.size()), lv.end());
  }
  return info;
}

// `order`: which order of the levels of each SCC (analyse_sccs; see translate()).
Buchi degeneralize(const Generalized& g, const std::vector<std::string>& aps, const Budget& budget, int order = 0) {
  const SccInfo info = analyse_sccs(g, order);
  std::map<std::pair<int, int>, State> index;
  std::deque<std::pair<int, int>> todo;
  Buchi out(aps, 1, 0);
  index[{0, 0}] = 0;
  todo.emplace_back(0, 0);
  std::vector<int> first_level(g.states.size(), -1);  // the level of each state's first copy
  first_level[0] = 0;
  auto target = [&](int s, int level) {
    auto [it, fresh] = index.emplace(std::make_pair(s, level), 0);
    if (fresh) {
      if (first_level[static_cast<std::size_t>(s)] < 0) first_level[static_cast<std::size_t>(s)] = level;
      it->second = out.add_state();
      todo.emplace_back(s, level);
      budget.states(static_cast<std::size_t>(out.num_states()), "the degeneralised automaton");
    }
    return it->second;
  };
  while (!todo.empty()) {
    auto [s, level] = todo.front();
    todo.pop_front();
    budget.edges(out.num_edges(), "the degeneralised automaton");
    const State src = index.at({s, level});
    const int c = info.comp[static_cast<std::size_t>(s)];
    const auto& levels = info.levels[static_cast<std::size_t>(c)];
    for (const GEdge& e : g.edges[static_cast<std::size_t>(s)]) {
      const bool internal = info.comp[static_cast<std::size_t>(e.dst)] == c;
      if (!internal || !info.accepting[static_cast<std::size_t>(c)]) {
        // Entering an SCC: any level is correct (it only delays the next acceptance), so reuse
        // a copy of the target that exists already (Spot's level cache) instead of a new one.
        const int entry = first_level[static_cast<std::size_t>(e.dst)];
        out.add_edge(src, target(e.dst, internal || entry < 0 ? 0 : entry), e.guard, false);
        continue;
      }
      Guard rest = e.guard;
      for (std::size_t j = static_cast<std::size_t>(level); j < levels.size() && !rest.is_false(); ++j) {
        const Guard* cond = &rest;  // absent: the whole guard fulfils the set
        for (const auto& [set, cg] : e.acc)
          if (set == levels[j]) cond = &cg;
        const Guard fulfil = rest & *cond;
        const Guard stay = rest & !fulfil;
        if (!stay.is_false()) out.add_edge(src, target(e.dst, static_cast<int>(j)), stay, false);
        rest = fulfil;
      }
      if (!rest.is_false()) out.add_edge(src, target(e.dst, 0), rest, true);  // all sets seen: accept, restart
    }
  }
  return out;
}

// Above this size the subset construction of minimize_obligation is not tried: always up to
// 64 states, up to 256 when the automaton has at most 2048 edges (lily's 128-state safety
// automaton, 1143 edges, becomes Spot's 75; F g1 & ... & F g8, 6561 edges, is left alone).
constexpr int kMaxObligationStates = 64;
constexpr int kMaxObligationStatesSparse = 256;
constexpr int kMaxObligationEdgesSparse = 2048;

constexpr int kMaxNegationStates = 256;
constexpr long kMaxNegationEdges = 4096;

// Is the candidate WDBA `w` of f's automaton (L(f) ⊆ L(w) is known) equivalent to f? For a
// syntactic obligation it is (Spot skips the check then, too); otherwise L(w) ∩ L(¬f) = ∅ is
// checked on the translation of the negation, under the same budget (no check possible past
// it: the tableau automaton is kept).
bool exact_wdba(const Buchi& w, Formula f, Formula init, const TranslateOptions& options) {
  if (init->obligation || ltl::nnf(f)->obligation) return true;
  TranslateOptions negated = options;
  negated.minimize_obligations = false;
  negated.state_based = false;
  // The negation is only a certificate: past this budget the check is given up (deterministic,
  // unlike a time limit). The successful checks on genltl's families needed at most 17 states;
  // the failing ones spent seconds on negations of thousands (sejk-f 3, kv-psi).
  negated.max_states = std::min(options.max_states > 0 ? options.max_states : kMaxNegationStates, kMaxNegationStates);
  negated.max_edges = std::min(options.max_edges > 0 ? options.max_edges : kMaxNegationEdges, kMaxNegationEdges);
  try {
    const Buchi negation = translate(ltl::mk_not(f), negated);
    const auto empty = intersection_empty(w, negation);
    return empty && *empty;
  } catch (const TranslationLimit&) {
    return false;
  }
}

// GF(g) for a syntactic guarantee F g (Spot's gf-guarantee): the minimal WDBA W of F g is
// deterministic and terminal: it reaches its universal states T exactly when the word read so
// far is a good prefix of F g (every extension satisfies F g). Every edge into T is made
// accepting and redirected, letter by letter, to the state the initial state reaches on that
// letter (or to the initial state itself when that one is in T): the next segment starts at
// the letter that ended this one. T is dropped. An accepting run then cuts the word at
// strictly increasing positions r1 < r2 < ..., each segment a good prefix of F g read from
// its start, so F g holds at infinitely many positions: GF g. Conversely, every residual of F g
// contains F g (a prefix cannot undo an F), so from any state W's run on a word satisfying GF g
// reaches T again and again. So every state accepts exactly GF g, and the initial state can be
// any of them: the one with the fewest reachable states is taken. Needs the APs of F g to be
// those of the formula (the letters are the same bits then); std::nullopt otherwise, when W is
// not found within its limits, or when W does not have that shape.
std::optional<Buchi> gf_guarantee(Formula init, const std::vector<std::string>& aps, const TranslateOptions& options) {
  if (init->op != Op::G || init->kids[0]->op != Op::F || !init->kids[0]->guarantee) return std::nullopt;
  const Formula fg = init->kids[0];
  if (ltl::atomic_propositions(fg) != aps) return std::nullopt;
  TranslateOptions inner = options;
  inner.state_based = false;
  const auto w = wdba_candidate(translate(fg, inner));
  if (!w) return std::nullopt;
  // T: the states whose edges all accept and stay in T, covering every letter.
  const int n = w->num_states();
  std::vector<bool> in_t(static_cast<std::size_t>(n), true);
  for (bool changed = true; changed;) {
    changed = false;
    for (State q = 0; q < n; ++q) {
      if (!in_t[static_cast<std::size_t>(q)]) continue;
      Guard cover;
      bool ok = true;
      for (int e : w->out(q)) {
        const Edge& ed = w->edges()[static_cast<std::size_t>(e)];
        if (!ed.accepting || !in_t[static_cast<std::size_t>(ed.dst)]) ok = false;
        cover = cover | ed.guard;
      }
      if (!ok || !Guard::truth().implies(cover)) {
        in_t[static_cast<std::size_t>(q)] = false;
        changed = true;
      }
    }
  }
  const State w0 = w->initial();
  if (in_t[static_cast<std::size_t>(w0)]) return std::nullopt;  // F g is true
  for (const Edge& e : w->edges())
    if (!in_t[static_cast<std::size_t>(e.src)] && e.accepting) return std::nullopt;  // not terminal
  std::vector<int> id(static_cast<std::size_t>(n), -1);
  int m = 0;
  for (State q = 0; q < n; ++q)
    if (!in_t[static_cast<std::size_t>(q)]) id[static_cast<std::size_t>(q)] = m++;
  Buchi b(aps, m, id[static_cast<std::size_t>(w0)]);
  for (const Edge& e : w->edges()) {
    if (in_t[static_cast<std::size_t>(e.src)]) continue;
    const int src = id[static_cast<std::size_t>(e.src)];
    if (!in_t[static_cast<std::size_t>(e.dst)]) {
      b.add_edge(src, id[static_cast<std::size_t>(e.dst)], e.guard, false);
      continue;
    }
    Guard rest = e.guard;
    for (int k : w->out(w0)) {  // W is deterministic: w0's guards are disjoint
      const Edge& first = w->edges()[static_cast<std::size_t>(k)];
      const Guard piece = rest & first.guard;
      if (piece.is_false()) continue;
      b.add_edge(src, in_t[static_cast<std::size_t>(first.dst)] ? id[static_cast<std::size_t>(w0)] : id[static_cast<std::size_t>(first.dst)], piece, true);
      rest = rest & !first.guard;
    }
    if (!rest.is_false()) b.add_edge(src, id[static_cast<std::size_t>(w0)], rest, true);  // W incomplete at w0
  }
  // The initial state with the fewest reachable states (the first such, for determinism).
  State best = b.initial();
  int best_count = m + 1;
  for (State q = 0; q < m; ++q) {
    std::vector<bool> seen(static_cast<std::size_t>(m), false);
    std::vector<State> stack{q};
    seen[static_cast<std::size_t>(q)] = true;
    int count = 0;
    while (!stack.empty()) {
      const State s = stack.back();
      stack.pop_back();
      ++count;
      for (int e : b.out(s)) {
        const State d = b.edges()[static_cast<std::size_t>(e)].dst;
        if (!seen[static_cast<std::size_t>(d)]) {
          seen[static_cast<std::size_t>(d)] = true;
          stack.push_back(d);
        }
      }
    }
    if (count < best_count) {
      best_count = count;
      best = q;
    }
  }
  Buchi r(aps, m, best);
  for (const Edge& e : b.edges()) r.add_edge(e.src, e.dst, e.guard, e.accepting);
  return reduce(r);
}

}  // namespace

Buchi translate(ltl::Formula f, const TranslateOptions& options) {
  const Budget budget(options);
  Formula init = options.simplify ? ltl::simplify(f) : ltl::nnf(f);
  std::vector<std::string> aps = ltl::atomic_propositions(f);
  if (aps.size() > static_cast<std::size_t>(kMaxAps))
    throw std::invalid_argument("the formula has " + std::to_string(aps.size()) +
                                " atomic propositions; at most 64 are supported");
  Buchi result;
  if (init->op == Op::False) {
    result = Buchi(aps, 1, 0);
  } else {
    Generalized tgba = build_tgba(init, aps, budget);
    if (options.reduce) tgba = detail::reduce_generalized(tgba);
    Buchi ba = degeneralize(tgba, aps, budget);
    result = options.reduce ? reduce(ba) : remove_useless_states(ba);
    // The order of the levels matters (G(p0 -> F(p1 & XF p2)): 6 states in the sets' order, 4 in
    // the reverse one, as Spot's). With several sets, the reverse order is tried as well, on
    // automata small enough to simulate, and the smaller result kept (the first on a tie).
    // The attempt is optional: past the budget it is given up, not failed.
    // With 3 or 4 sets and at most 32 states, the rotations of both orders are tried too.
    if (options.reduce && tgba.num_sets > 1 && ba.num_states() <= 512) {
      const int orders = tgba.num_sets <= 2 || tgba.num_sets > 4 || ba.num_states() > 32 ? 2 : 2 * tgba.num_sets;
      for (int order = 1; order < orders; ++order) {
        try {
          Buchi other = reduce(degeneralize(tgba, aps, budget, order));
          if (other.num_states() < result.num_states() ||
              (other.num_states() == result.num_states() && other.num_edges() < result.num_edges()))
            result = std::move(other);
        } catch (const TranslationLimit&) {
        }
      }
    }
    if (options.reduce && options.minimize_obligations && (result.num_states() <= kMaxObligationStates ||
                                                                (result.num_states() <= kMaxObligationStatesSparse &&
                                                                 result.num_edges() <= kMaxObligationEdgesSparse)))
      if (auto w = wdba_candidate(result))
        if (w->num_states() < result.num_states() ||
            (w->num_states() == result.num_states() && w->num_edges() < result.num_edges()))
          if (exact_wdba(*w, f, init, options)) result = std::move(*w);
    if (options.reduce && options.minimize_obligations && result.num_states() > 1)
      if (auto b = gf_guarantee(init, aps, options))
        if (b->num_states() < result.num_states() ||
            (b->num_states() == result.num_states() && b->num_edges() < result.num_edges()))
          result = std::move(*b);
  }
  if (options.state_based) {
    result = to_state_based(result);
    budget.states(static_cast<std::size_t>(result.num_states()), "the state-based automaton");
  }
  result.set_name(ltl::to_string(f));
  return result;
}

Buchi translate(const std::string& formula, const TranslateOptions& options) {
  return translate(ltl::parse(formula), options);
}

}  // namespace mvltl::automata
