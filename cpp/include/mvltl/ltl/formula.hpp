#pragma once
/// \file formula.hpp
/// Hash-consed LTL formulas (Spot's design: a formula is a one-pointer handle into a
/// global intern table, so `==` is a pointer comparison and structurally equal formulas
/// are shared). Nodes are never freed: the table only grows, which is what a planner
/// that translates a handful of tasks per process needs. The table is guarded by a
/// mutex, so formulas may be built from several threads (the bindings release the GIL).
///
/// The factory functions apply only cheap, always-valid identities (flattening and
/// sorting of `&`/`|`, constants, idempotence such as `F F a = F a`); the real rewriting
/// lives in simplify.hpp.
#include <cstdint>
#include <string>
#include <vector>

namespace mvltl::ltl {

enum class Op : std::uint8_t {
  True, False, Ap, Not, X, F, G,    // nullary and unary
  U, R, W, M, Implies, Equiv, Xor,  // binary (child 0 = left, child 1 = right)
  And, Or                           // n-ary, children sorted by structure (`precedes`), no duplicates
};

struct Node;
/// A formula: a handle to an interned node. Compare with `==`; order with `precedes`.
using Formula = const Node*;

struct Node {
  Op op;
  std::uint32_t id;              ///< creation order; unique per structure, but it depends on
                                 ///< what the process built before: a key, never an order
  std::vector<Formula> kids;
  std::string name;              ///< AP name for Op::Ap
  // Syntactic classes, computed once at construction (Spot's `is_eventual` etc.).
  bool boolean;                  ///< no temporal operator
  bool eventual;                 ///< f == F f (closed under adding a finite prefix)
  bool universal;                ///< f == G f (closed under taking suffixes)
  bool nnf;                      ///< negation only on APs, no ->, <->, xor
  // The syntactic safety / guarantee / obligation classes of Černá & Pelánek (2003), with
  // Spot's rules (`is_syntactic_safety` etc.): sufficient, not necessary, conditions for the
  // language to be a safety, guarantee or obligation property. Obligations are recognised
  // by weak deterministic automata (automata/wdba.hpp relies on this).
  bool safety;                   ///< e.g. G a, a W b, a R b over safety children
  bool guarantee;                ///< e.g. F a, a U b, a M b over guarantee children
  bool obligation;               ///< Boolean combinations of the two, and e.g. obligation U guarantee
  std::uint32_t size;            ///< number of nodes of the tree (saturating)
};

Formula mk_true();
Formula mk_false();
Formula mk_ap(const std::string& name);
Formula mk_not(Formula f);
Formula mk_unary(Op op, Formula f);               ///< X, F, G, Not
Formula mk_binary(Op op, Formula a, Formula b);   ///< U R W M Implies Equiv Xor And Or
Formula mk_and(std::vector<Formula> fs);
Formula mk_or(std::vector<Formula> fs);
inline Formula mk_and(Formula a, Formula b) { return mk_and(std::vector<Formula>{a, b}); }
inline Formula mk_or(Formula a, Formula b) { return mk_or(std::vector<Formula>{a, b}); }

inline bool is_literal(Formula f) {
  return f->op == Op::Ap || (f->op == Op::Not && f->kids[0]->op == Op::Ap);
}
inline bool is_suspendable(Formula f) { return f->eventual && f->universal; }

/// A total order on formulas that depends only on their structure (operator, AP name,
/// children), never on intern ids or addresses, so that whatever orders formulas (the
/// children of `&`/`|`, the translator's states and acceptance sets) gives the same result in
/// every process. Literals order by AP name (`a < !a < b`), then come the other operators.
/// Returns <0, 0 or >0.
int compare(Formula a, Formula b);
inline bool precedes(Formula a, Formula b) { return compare(a, b) < 0; }
struct Precedes {
  bool operator()(Formula a, Formula b) const { return compare(a, b) < 0; }
};

/// Sorted, duplicate-free AP names occurring in `f`.
std::vector<std::string> atomic_propositions(Formula f);

}  // namespace mvltl::ltl
