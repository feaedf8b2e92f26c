#include "mvltl/automata/translate.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <optional>
#include <unordered_map>

#include "budget.hpp"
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
// The budget of TranslateOptions: checked as the automata grow. The time limit and the stop
// request hold for the whole translation: a translation started inside another one (the
// language checks, the WDBA's negation) stops at the outer one's deadline too, and the active
// budget of the thread is what detail::poll_translation_budget() checks from other loops.
class Budget {
 public:
  explicit Budget(const TranslateOptions& o) : o_(o), parent_(active_) {
    if (o.time_limit > 0)
      deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.time_limit));
    if (parent_ && parent_->deadline_ && (!deadline_ || *parent_->deadline_ < *deadline_)) {
      deadline_ = parent_->deadline_;
      limit_ = parent_->limit_;
    } else {
      limit_ = o.time_limit;
    }
    active_ = this;
  }
  ~Budget() { active_ = parent_; }
  Budget(const Budget&) = delete;
  Budget& operator=(const Budget&) = delete;

  void states(std::size_t n, const char* stage) const {
    if (o_.max_states > 0 && n > static_cast<std::size_t>(o_.max_states))
      throw TranslationLimit("max_states", std::string("translation stopped: ") + stage + " has more than max_states = " +
                                               std::to_string(o_.max_states) + " states");
  }
  void edges(std::size_t n, const char* stage) const {
    if (o_.max_edges > 0 && n > static_cast<std::size_t>(o_.max_edges))
      throw TranslationLimit("max_edges", std::string("translation stopped: ") + stage + " has more than max_edges = " +
                                              std::to_string(o_.max_edges) + " edges");
    poll(stage);
  }
  /// The time limit and the stop request (this translation's and the enclosing ones').
  void poll(const char* stage) const {
    if (deadline_ && Clock::now() > *deadline_) {
      std::string limit = std::to_string(limit_);
      limit.erase(limit.find_last_not_of('0') + 1);
      if (limit.back() == '.') limit.pop_back();
      throw TranslationLimit("time_limit", std::string("translation stopped: time_limit = ") + limit +
                                               " s reached while building " + stage);
    }
    for (const Budget* b = this; b; b = b->parent_)
      if (b->o_.stop && b->o_.stop())
        throw TranslationLimit("interrupted", std::string("translation stopped on request while building ") + stage);
  }
  static const Budget* active() { return active_; }

 private:
  using Clock = std::chrono::steady_clock;
  const TranslateOptions& o_;
  const Budget* parent_;
  std::optional<Clock::time_point> deadline_;
  double limit_ = 0;
  static thread_local const Budget* active_;
};

thread_local const Budget* Budget::active_ = nullptr;

}  // namespace

void detail::poll_translation_budget(const char* stage) {
  if (const Budget* b = Budget::active()) b->poll(stage);
}

namespace {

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
        detail::poll_translation_budget("a tableau expansion");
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
    for (std::size_t l = 0; l < ts.size(); ++l) {
      // (quadratic in the terms: F a0 & ... & F a16 expands to 2^17 of them)
      if (l % 256 == 255) detail::poll_translation_budget("a tableau expansion");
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
Buchi degeneralize(const Generalized& g, const std::vector<std::string>& aps, const Budget& budget, int order = 0,
                   bool restart_counting = true) {
  const SccInfo info = analyse_sccs(g, order);
  std::map<std::pair<int, int>, State> index;
  std::deque<std::pair<int, int>> todo;
  Buchi out(aps, 1, 0);
  index[{0, 0}] = 0;
  todo.emplace_back(0, 0);
  std::vector<int> first_level(g.states.size(), -1);  // the level of each state's first copy
  first_level[0] = 0;
  // common[s][k]: every edge from s inside its SCC fulfils the set levels[k] on all its letters.
  // Arriving in s waiting for such a set, the next edge is sure to bring it, so the level can
  // pass it at once (Spot's degeneralisation does the same with the marks common to a state's
  // outgoing edges). An accepting run still takes every set between two accepting edges: the
  // credited ones on the edge right after (edges leaving the SCC are on no accepting cycle).
  std::vector<std::vector<bool>> common(g.states.size());
  for (std::size_t s = 0; s < g.states.size(); ++s) {
    const int c = info.comp[s];
    if (!info.accepting[static_cast<std::size_t>(c)]) continue;
    const auto& levels = info.levels[static_cast<std::size_t>(c)];
    common[s].assign(levels.size(), true);
    for (const GEdge& e : g.edges[s]) {
      if (info.comp[static_cast<std::size_t>(e.dst)] != c) continue;
      for (std::size_t k = 0; k < levels.size(); ++k)
        for (const auto& [set, cg] : e.acc)
          if (set == levels[k] && !e.guard.implies(cg)) common[s][k] = false;
    }
  }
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
      // Climbs the levels from `from` on the letters `rest`: the letters that miss levels[j]
      // stay at j (or past the levels the next edge is sure to bring, accepting when that ends
      // the round); the rest goes on. Returns the letters that fulfil every level from `from`.
      // `ends_round`: the edge already accepts (a counting restart).
      const auto climb = [&](Guard rest, std::size_t from, bool ends_round) {
        for (std::size_t j = from; j < levels.size() && !rest.is_false(); ++j) {
          const Guard* cond = &rest;  // absent: the whole guard fulfils the set
          for (const auto& [set, cg] : e.acc)
            if (set == levels[j]) cond = &cg;
          const Guard fulfil = rest & *cond;
          const Guard stay = rest & !fulfil;
          if (!stay.is_false()) {
            std::size_t next = j;
            const auto& credit = common[static_cast<std::size_t>(e.dst)];
            while (next < levels.size() && credit[next]) ++next;
            const bool round = next == levels.size();
            out.add_edge(src, target(e.dst, round ? 0 : static_cast<int>(next)), stay, ends_round || round);
          }
          rest = fulfil;
        }
        return rest;
      };
      Guard rest = climb(e.guard, static_cast<std::size_t>(level), false);
      // All sets seen: accept and restart, the new round counting this edge's sets from level 0
      // again (the edge then ends one round and starts the next: an accepting run still sees
      // every set in each round, and the rounds end at increasing positions).
      if (restart_counting) rest = climb(rest, 0, true);
      if (!rest.is_false()) out.add_edge(src, target(e.dst, 0), rest, true);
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

Buchi translate_one(Formula f, const TranslateOptions& options);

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
    const Buchi negation = translate_one(ltl::mk_not(f), negated);
    const auto empty = intersection_empty(w, negation);
    return empty && *empty;
  } catch (const TranslationLimit&) {
    return false;
  }
}

// Whether `a` is the smaller automaton: fewer states, then fewer edges (a tie is not smaller,
// so the candidate tried first is kept).
bool smaller(const Buchi& a, const Buchi& b) {
  return a.num_states() < b.num_states() || (a.num_states() == b.num_states() && a.num_edges() < b.num_edges());
}

// The states reachable from `from` (itself included).
std::vector<bool> reachable_from(const Buchi& a, State from) {
  std::vector<bool> seen(static_cast<std::size_t>(a.num_states()), false);
  std::vector<State> stack{from};
  seen[static_cast<std::size_t>(from)] = true;
  while (!stack.empty()) {
    const State s = stack.back();
    stack.pop_back();
    for (int e : a.out(s)) {
      const State d = a.edges()[static_cast<std::size_t>(e)].dst;
      if (!seen[static_cast<std::size_t>(d)]) {
        seen[static_cast<std::size_t>(d)] = true;
        stack.push_back(d);
      }
    }
  }
  return seen;
}

// Letter histories (used by gf_guarantee): h[q][d] is the union, over the edges entering q from
// states reachable from the initial state, of the source's h[d-1] (h[q][0]: of the edges'
// guards); q has a history of depth d+1 only when every such source has one of depth d. Then on
// every finite run of `a` from its initial state that ends in q after p letters, the letter
// d+1 steps before the end lies in h[q][d], for every d < min(p, h[q].size()) (induction on d:
// the run's last edge comes from a reachable source whose history is one shorter). Letters
// before position 0 are not constrained (the initial state may have a history). At most
// `depth` letters.
std::vector<std::vector<Guard>> letter_histories(const Buchi& a, std::size_t depth) {
  const std::size_t n = static_cast<std::size_t>(a.num_states());
  const std::vector<bool> live = reachable_from(a, a.initial());
  std::vector<std::vector<Guard>> h(n);
  if (depth == 0) return h;
  std::vector<Guard> next(n);
  std::vector<bool> entered(n, false);
  for (const Edge& e : a.edges()) {
    if (!live[static_cast<std::size_t>(e.src)]) continue;
    next[static_cast<std::size_t>(e.dst)] = next[static_cast<std::size_t>(e.dst)] | e.guard;
    entered[static_cast<std::size_t>(e.dst)] = true;
  }
  for (std::size_t q = 0; q < n; ++q)
    if (entered[q]) h[q].push_back(next[q]);
  for (std::size_t d = 1; d < depth; ++d) {
    std::fill(next.begin(), next.end(), Guard());
    std::vector<bool> short_source(n, false);
    for (const Edge& e : a.edges()) {
      const std::size_t src = static_cast<std::size_t>(e.src), dst = static_cast<std::size_t>(e.dst);
      if (!live[src] || h[dst].size() != d) continue;
      if (h[src].size() >= d)
        next[dst] = next[dst] | h[src][d - 1];
      else
        short_source[dst] = true;
    }
    bool grew = false;
    for (std::size_t q = 0; q < n; ++q)
      if (h[q].size() == d && !short_source[q] && !next[q].is_false()) {
        h[q].push_back(next[q]);
        grew = true;
      }
    if (!grew) break;
  }
  return h;
}

// GF(g) for a syntactic guarantee F g (Spot's gf-guarantee), from an automaton A of F g that is
// terminal: it reaches its universal states T (all edges accepting, staying in T, covering every
// letter) exactly when the word read so far is a good prefix of F g (every extension satisfies
// F g), and no other edge accepts (std::nullopt otherwise, or when F g is true). Every edge into
// T is made accepting and redirected so that a new segment starts; T is dropped. An accepting
// run then cuts the word into segments whose starts grow without bound, each a good prefix of
// F g read from its start, so F g holds at infinitely many positions: GF g. How the next segment
// starts depends on A:
// - deterministic A (the minimal WDBA): on the letter ℓ, to δ(δ*(A0, replayed letters), ℓ), the
//   replayed letters being the last hlen ones before the edge (history replay, below; hlen = 0:
//   the state the initial state reaches on ℓ, or the initial state when that one is in T).
//   Every residual of F g contains F g (a prefix cannot undo an F), so from any state A's run on
//   a word satisfying GF g reaches T again and again: every state accepts GF g, and the initial
//   state may be any of them: the one with the fewest reachable states is taken;
// - nondeterministic A: see below; the initial state stays.
// A's APs must be those of the formula (the letters are the same bits then).
std::optional<Buchi> gf_from_terminal(const Buchi& aut, const std::vector<std::string>& aps) {
  const Buchi* w = &aut;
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
  const Sccs sccs = strongly_connected_components(*w);
  for (const Edge& e : w->edges())  // an edge between SCCs may accept: it is on no cycle
    if (!in_t[static_cast<std::size_t>(e.src)] && e.accepting &&
        sccs.comp[static_cast<std::size_t>(e.src)] == sccs.comp[static_cast<std::size_t>(e.dst)])
      return std::nullopt;  // not terminal
  std::vector<int> id(static_cast<std::size_t>(n), -1);
  int m = 0;
  for (State q = 0; q < n; ++q)
    if (!in_t[static_cast<std::size_t>(q)]) id[static_cast<std::size_t>(q)] = m++;
  const auto wedge = [&](int k) -> const Edge& { return w->edges()[static_cast<std::size_t>(k)]; };
  const auto terminal = [&](State q) { return static_cast<bool>(in_t[static_cast<std::size_t>(q)]); };
  bool deterministic = true;
  for (State q = 0; q < n && deterministic; ++q)
    for (std::size_t i = 0; i < w->out(q).size() && deterministic; ++i)
      for (std::size_t j = i + 1; j < w->out(q).size() && deterministic; ++j)
        deterministic = !wedge(w->out(q)[i]).guard.intersects(wedge(w->out(q)[j]).guard);

  if (!deterministic) {
    // A nondeterministic terminal automaton (the tableau's, e.g. F(a <-> XXXa): a loop on the
    // initial state that guesses where the window starts). Its other states need not accept all
    // of F g, so the initial state stays. Every edge into T goes back to the initial state,
    // accepting (the next segment starts at the next letter), or, when the initial state lies on
    // no cycle (nothing else would enter it), it is combined with the initial state's edges on
    // the same letter (the next segment starts at this letter; an initial edge into T gives the
    // initial state). Sound as above; complete because from the initial state some run on a
    // suffix satisfying F g reaches T, and each of its first edges is among the combinations.
    std::vector<bool> back(static_cast<std::size_t>(n), false);  // reached from w0 by >= 1 edge
    std::vector<State> stack{w0};
    while (!stack.empty()) {
      const State q = stack.back();
      stack.pop_back();
      for (int k : w->out(q))
        if (!back[static_cast<std::size_t>(wedge(k).dst)]) {
          back[static_cast<std::size_t>(wedge(k).dst)] = true;
          stack.push_back(wedge(k).dst);
        }
    }
    const bool restart = back[static_cast<std::size_t>(w0)];
    const int i0 = id[static_cast<std::size_t>(w0)];
    Buchi b(aps, m, i0);
    for (const Edge& e : w->edges()) {
      if (terminal(e.src)) continue;
      const int src = id[static_cast<std::size_t>(e.src)];
      if (!terminal(e.dst)) {
        b.add_edge(src, id[static_cast<std::size_t>(e.dst)], e.guard, false);
      } else if (restart || e.src == w0) {
        b.add_edge(src, i0, e.guard, true);
      } else {
        Guard rest = e.guard;
        for (int j : w->out(w0)) {
          const Guard piece = e.guard & wedge(j).guard;
          if (piece.is_false()) continue;
          b.add_edge(src, terminal(wedge(j).dst) ? i0 : id[static_cast<std::size_t>(wedge(j).dst)], piece, true);
          rest = rest & !wedge(j).guard;
        }
        if (!rest.is_false()) b.add_edge(src, i0, rest, true);
      }
    }
    return reduce(b);
  }

  // History replay (the idea of Spot's gf-guarantee for a deterministic W): an edge src -> T on
  // the letters g is redirected to δ(δ*(w0, h[hlen-1] ... h[0]), ℓ) for ℓ in g, where h are the
  // letters W's histories say precede src, instead of δ(w0, ℓ): the next segment then starts
  // hlen letters before this one ends, and keeps the window of the last letters (GF(a <-> XXa):
  // 6 -> 4 states, GF(a <-> XXXa): 14 -> 8). hlen is the longest for which every replay step follows one edge whose
  // guard contains h[pos], no step lands in T, and the steps on g cover g without reaching T;
  // hlen = 0 is the plain restart. The letters replayed must be the real ones in the automaton
  // B built here; that is checked on B's own histories below.
  const auto hw = letter_histories(*w, static_cast<std::size_t>(n));
  struct Replay {
    int cap = 0;             // the longest hlen still allowed
    int hlen = 0;
    State moved = 0;         // δ*(w0, replayed letters)
    std::vector<int> path;   // path[pos]: W's edge followed on the letter h[pos]
  };
  std::vector<Replay> replay(w->edges().size());
  const auto choose = [&](int k) {
    Replay& r = replay[static_cast<std::size_t>(k)];
    const Edge& e = wedge(k);
    const auto& h = hw[static_cast<std::size_t>(e.src)];
    r.hlen = 0;
    r.moved = w0;
    r.path.clear();
    for (int hlen = std::min(r.cap, static_cast<int>(h.size())); hlen > 0; --hlen) {
      State q = w0;
      std::vector<int> path(static_cast<std::size_t>(hlen), -1);
      bool ok = true;
      for (int pos = hlen - 1; pos >= 0 && ok; --pos) {
        ok = false;
        for (int j : w->out(q))
          if (h[static_cast<std::size_t>(pos)].implies(wedge(j).guard)) {
            ok = !terminal(wedge(j).dst);
            path[static_cast<std::size_t>(pos)] = j;
            q = wedge(j).dst;
            break;
          }
      }
      if (!ok) continue;
      Guard covered;
      for (int j : w->out(q))
        if (wedge(j).guard.intersects(e.guard)) {
          if (terminal(wedge(j).dst)) ok = false;
          covered = covered | wedge(j).guard;
        }
      if (!ok || !e.guard.implies(covered)) continue;
      r.hlen = hlen;
      r.moved = q;
      r.path = std::move(path);
      return;
    }
  };
  for (std::size_t k = 0; k < w->edges().size(); ++k) {
    const Edge& e = w->edges()[k];
    if (terminal(e.src) || !terminal(e.dst)) continue;
    replay[k].cap = static_cast<int>(hw[static_cast<std::size_t>(e.src)].size());
    choose(static_cast<int>(k));
  }

  const auto build = [&]() {
    Buchi b(aps, m, id[static_cast<std::size_t>(w0)]);
    for (std::size_t k = 0; k < w->edges().size(); ++k) {
      const Edge& e = w->edges()[k];
      if (terminal(e.src)) continue;
      const int src = id[static_cast<std::size_t>(e.src)];
      if (!terminal(e.dst)) {
        b.add_edge(src, id[static_cast<std::size_t>(e.dst)], e.guard, false);
        continue;
      }
      const State from = replay[k].moved;  // w0 when hlen = 0
      Guard rest = e.guard;
      for (int j : w->out(from)) {  // W is deterministic: the guards are disjoint
        const Edge& next = wedge(j);
        const Guard piece = rest & next.guard;
        if (piece.is_false()) continue;
        b.add_edge(src, terminal(next.dst) ? id[static_cast<std::size_t>(w0)] : id[static_cast<std::size_t>(next.dst)], piece, true);
        rest = rest & !next.guard;
      }
      if (!rest.is_false()) b.add_edge(src, id[static_cast<std::size_t>(w0)], rest, true);  // W incomplete at w0
    }
    return b;
  };

  // The initial state with the fewest reachable states (the first such, for determinism).
  const auto with_best_initial = [&](const Buchi& b) {
    State best = b.initial();
    int best_count = m + 1;
    for (State q = 0; q < m; ++q) {
      const auto seen = reachable_from(b, q);
      const int count = static_cast<int>(std::count(seen.begin(), seen.end(), true));
      if (count < best_count) {
        best_count = count;
        best = q;
      }
    }
    Buchi r(aps, m, best);
    for (const Edge& e : b.edges()) r.add_edge(e.src, e.dst, e.guard, e.accepting);
    return r;
  };

  // Soundness of the replay, checked on the final automaton B: B's own histories bound the
  // letters that really precede each state on every run of B (letter_histories; letters before
  // position 0 are not constrained). A redirected edge from src is sound when, at each replayed
  // depth pos < hlen, B's history of src at pos lies in the guard of W's edge followed at that
  // step: then a run of B that takes the edge at a position i >= hlen drives W, on the letters
  // i-hlen .. i, from w0 through `moved` to the state it enters, which is W's state after the
  // word read from s = i - hlen; later non-accepting edges follow W, so the next accepting edge
  // certifies a good prefix of F g read from s. Redirected edges taken before position H (the
  // largest hlen) are finitely many; the segments after them start at s >= i - H, which grows
  // without bound. W's histories do not guarantee this (a redirected edge brings its source's
  // past into its target), so where the check fails, that edge's hlen is lowered and B rebuilt:
  // hlen only decreases, and 0 needs no history, so this ends.
  Buchi r;
  for (;;) {
    r = with_best_initial(build());
    int depth = 0;
    for (const Replay& rp : replay) depth = std::max(depth, rp.hlen);
    if (depth == 0) break;
    const auto hb = letter_histories(r, static_cast<std::size_t>(depth));
    const std::vector<bool> reach = reachable_from(r, r.initial());
    bool lowered = false;
    for (std::size_t k = 0; k < replay.size(); ++k) {
      Replay& rp = replay[k];
      if (rp.hlen == 0) continue;
      const State src = id[static_cast<std::size_t>(w->edges()[k].src)];
      if (!reach[static_cast<std::size_t>(src)]) continue;  // its edges are on no run of B
      const auto& h = hb[static_cast<std::size_t>(src)];
      bool ok = true;
      for (int pos = 0; pos < rp.hlen && ok; ++pos)
        ok = static_cast<std::size_t>(pos) < h.size() &&
             h[static_cast<std::size_t>(pos)].implies(wedge(rp.path[static_cast<std::size_t>(pos)]).guard);
      if (!ok) {
        rp.cap = rp.hlen - 1;
        choose(static_cast<int>(k));
        lowered = true;
      }
    }
    if (!lowered) break;
  }
  return reduce(r);
}

std::optional<Buchi> gf_guarantee(Formula init, const std::vector<std::string>& aps, const TranslateOptions& options) {
  if (init->op != Op::G || init->kids[0]->op != Op::F || !init->kids[0]->guarantee) return std::nullopt;
  const Formula fg = init->kids[0];
  if (ltl::atomic_propositions(fg) != aps) return std::nullopt;
  TranslateOptions inner = options;
  inner.state_based = false;
  inner.minimize_obligations = false;
  // Two candidates, the smaller kept (the first on a tie): from the minimal WDBA of F g
  // (deterministic: with history replay), and from the tableau's automaton of F g when it is
  // terminal (often nondeterministic and smaller: GF(a <-> XXXa) 7 states against 8).
  const Buchi a = translate_one(fg, inner);
  std::optional<Buchi> best;
  if (const auto w = wdba_candidate(a)) best = gf_from_terminal(*w, aps);
  if (auto other = gf_from_terminal(a, aps))
    if (!best || smaller(*other, *best))
      best = std::move(other);
  return best;
}

// Language-based removal of operands (session 9; Spot's simplifier has language-containment
// checks of this kind). In an And (an Or) at the top of the formula, or under its leading
// F, G and X operators: a conjunct that is valid (a disjunct that is unsatisfiable) is dropped,
// and, with at most 4 operands, a conjunct implied by another conjunct (a disjunct implying
// another disjunct). Each test translates a small formula (the operands have at most 24 nodes)
// under a small budget and asks whether its automaton is empty: x valid iff L(!x) = ∅, x
// implies y iff L(x & !y) = ∅. The tests are exact (our translation is) and replacing an
// operand by an equivalent formula keeps the language in any context, so the formula keeps its
// language; a test past the budget drops nothing. genltl's sb pattern
// G(p0 -> F p1) & ((X p0 U p1) | !X(p0 U (p0 & p1))) has a valid second conjunct
// (X(p0 U (p0 & p1)) implies X p0 U p1) that no syntactic rule sees: 6 -> 2 states (Spot 2);
// sejk's FG(G p0 | F!p1 | GF(p0 & X p1)) is F(G p0 | GF(...)) where G p0 implies GF(...): 5 -> 3.
constexpr std::uint32_t kMaxLanguageCheckSize = 24;
constexpr std::size_t kMaxPairwiseOperands = 4;

Formula drop_by_language(Formula init, const TranslateOptions& options, int depth = 0) {
  if (depth < 3 && (init->op == Op::F || init->op == Op::G || init->op == Op::X)) {
    const Formula inner = drop_by_language(init->kids[0], options, depth + 1);
    return inner == init->kids[0] ? init : ltl::simplify(ltl::mk_unary(init->op, inner));
  }
  if (init->op != Op::And && init->op != Op::Or) return init;
  const bool conj = init->op == Op::And;
  TranslateOptions small = options;
  small.state_based = false;
  small.reduce = false;  // emptiness needs no reductions; and no language checks inside a check
  small.max_states = 64;
  small.max_edges = 1024;
  const auto empty = [&](Formula g) {
    try {
      return translate_one(g, small).num_edges() == 0;
    } catch (const TranslationLimit&) {
      return false;
    }
  };
  const auto small_enough = [](Formula k) { return k->size <= kMaxLanguageCheckSize && !k->boolean; };
  std::vector<Formula> kept;
  for (Formula k : init->kids)
    if (!(small_enough(k) && empty(conj ? ltl::mk_not(k) : k))) kept.push_back(k);
  if (kept.size() >= 2 && kept.size() <= kMaxPairwiseOperands) {
    // x is dropped when another operand y still kept makes it redundant: And: y implies x; Or:
    // x implies y. Two equivalent operands: the first one found redundant goes, the other stays.
    std::vector<bool> gone(kept.size(), false);
    for (std::size_t i = 0; i < kept.size(); ++i) {
      if (!small_enough(kept[i])) continue;
      for (std::size_t j = 0; j < kept.size() && !gone[i]; ++j) {
        if (i == j || gone[j] || !small_enough(kept[j])) continue;
        const Formula x = kept[i], y = kept[j];
        if (empty(conj ? ltl::mk_and(y, ltl::mk_not(x)) : ltl::mk_and(x, ltl::mk_not(y)))) gone[i] = true;
      }
    }
    std::vector<Formula> rest;
    for (std::size_t i = 0; i < kept.size(); ++i)
      if (!gone[i]) rest.push_back(kept[i]);
    kept = std::move(rest);
  }
  if (kept.size() == init->kids.size()) return init;
  return ltl::simplify(conj ? ltl::mk_and(kept) : ltl::mk_or(kept));
}

// One translation under the simplifier's current variant (translate() below chooses).
Buchi translate_one(Formula f, const TranslateOptions& options) {
  const Budget budget(options);
  Formula init = options.simplify ? ltl::simplify(f) : ltl::nnf(f);
  if (options.simplify && options.reduce) init = drop_by_language(init, options);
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
    // The restart that counts the accepting edge's sets again (degeneralize) can add edges for
    // no state saved (G!o & GF g1 & ... & GF g12: 145 edges instead of 90), so with several sets
    // each order is degeneralised both ways and the one with fewer states before the reductions
    // kept (without the counting restart on a tie); only that one is reduced.
    const auto degeneralize_best = [&](int order) {
      Buchi counting = degeneralize(tgba, aps, budget, order, true);
      if (tgba.num_sets <= 1) return counting;
      Buchi plain = degeneralize(tgba, aps, budget, order, false);
      return plain.num_states() <= counting.num_states() ? plain : counting;
    };
    Buchi ba = degeneralize_best(0);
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
          Buchi other = reduce(degeneralize_best(order));
          if (smaller(other, result))
            result = std::move(other);
        } catch (const TranslationLimit&) {
        }
      }
    }
    if (options.reduce && options.minimize_obligations && (result.num_states() <= kMaxObligationStates ||
                                                                (result.num_states() <= kMaxObligationStatesSparse &&
                                                                 result.num_edges() <= kMaxObligationEdgesSparse)))
      if (auto w = wdba_candidate(result))
        if (smaller(*w, result))
          if (exact_wdba(*w, f, init, options)) result = std::move(*w);
    if (options.reduce && options.minimize_obligations && result.num_states() > 1)
      if (auto b = gf_guarantee(init, aps, options))
        if (smaller(*b, result))
          result = std::move(*b);
  }
  // Edges between SCCs may accept or not as we please (they are on no cycle); the reductions
  // run again with all of them accepting, the smaller kept (session 9: XF p2 & ((!p2 | G p3) R p2)
  // 5 -> 4 states, Spot's 4: the copy of a state whose loop accepts, entered once, merges with it).
  // Only on small automata (at most 64 states and 256 edges: lily's 75-state WDBA, 546 edges,
  // took 4 s), and when a mark changes.
  if (options.reduce && result.num_edges() > 0 && result.num_states() > 1 && result.num_states() <= 64 &&
      result.num_edges() <= 256) {
    Buchi marked = mark_transient_edges(result, true);
    bool changed = false;
    for (std::size_t i = 0; i < marked.edges().size() && !changed; ++i)
      changed = marked.edges()[i].accepting != result.edges()[i].accepting;
    Buchi other = changed ? reduce(marked) : result;
    if (smaller(other, result))
      result = std::move(other);
  }
  if (options.state_based) {
    result = to_state_based(result);
    budget.states(static_cast<std::size_t>(result.num_states()), "the state-based automaton");
  }
  result.set_name(ltl::to_string(f));
  return result;
}

}  // namespace

// The simplifier rewrites a W e (e eventual) to G a | e; neither form gives the smaller automaton
// every time (ltl::KeepEventualWeakUntil), so where the two simplified formulas differ both are
// translated and the smaller automaton kept (states, then edges; the usual form on a tie). The
// second attempt is optional: past the budget it is given up, not failed.
Buchi translate(ltl::Formula f, const TranslateOptions& options) {
  Buchi result = translate_one(f, options);
  if (!options.simplify) return result;
  Formula kept;
  {
    const ltl::KeepEventualWeakUntil keep;
    kept = ltl::simplify(f);
  }
  if (kept == ltl::simplify(f)) return result;
  try {
    const ltl::KeepEventualWeakUntil keep;
    Buchi other = translate_one(f, options);
    if (smaller(other, result))
      result = std::move(other);
  } catch (const TranslationLimit&) {
  }
  return result;
}

Buchi translate(const std::string& formula, const TranslateOptions& options) {
  return translate(ltl::parse(formula), options);
}

}  // namespace mvltl::automata
