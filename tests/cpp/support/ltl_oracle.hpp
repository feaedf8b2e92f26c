#pragma once
// Test support shared by the C++ tests: a direct LTL evaluator on lasso words (the oracle the
// translator and the simplifier are checked against) and a seeded random formula generator.
// Independent of the simplifier and the translator on purpose.
#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "mvltl/ltl/formula.hpp"

namespace mvltl::testing {

/// prefix · cycle^ω; a letter is a bitset over an AP list (bit i = aps[i] holds).
struct Lasso {
  std::vector<std::uint64_t> prefix, cycle;
};

/// Each subformula gets a truth vector over the |prefix| + |cycle| distinct suffixes (the
/// successor of the last position is |prefix|). U/F/M are least fixpoints of their one-step
/// unfolding, R/G/W greatest fixpoints, computed by plain iteration (at most n+1 rounds).
class LassoEvaluator {
 public:
  LassoEvaluator(const Lasso& w, const std::vector<std::string>& aps) : aps_(aps) {
    letters_ = w.prefix;
    letters_.insert(letters_.end(), w.cycle.begin(), w.cycle.end());
    n_ = letters_.size();
    for (std::size_t i = 0; i < n_; ++i) succ_.push_back(i + 1 < n_ ? i + 1 : w.prefix.size());
  }
  bool holds(ltl::Formula f) { return eval(f)[0] != 0; }

 private:
  using Vec = std::vector<char>;
  using Op = ltl::Op;
  const std::vector<std::string>& aps_;
  std::vector<std::uint64_t> letters_;
  std::vector<std::size_t> succ_;
  std::size_t n_ = 0;
  std::unordered_map<ltl::Formula, Vec> memo_;

  template <class Step>
  Vec fixpoint(bool greatest, Step step) {
    Vec cur(n_, greatest ? 1 : 0);
    for (;;) {
      Vec nxt(n_);
      for (std::size_t i = 0; i < n_; ++i) nxt[i] = step(i, cur) ? 1 : 0;
      if (nxt == cur) return cur;
      cur.swap(nxt);
    }
  }

  const Vec& eval(ltl::Formula f) {
    if (auto it = memo_.find(f); it != memo_.end()) return it->second;
    Vec r(n_);
    const auto& k = f->kids;
    switch (f->op) {
      case Op::True: r.assign(n_, 1); break;
      case Op::False: r.assign(n_, 0); break;
      case Op::Ap: {
        std::uint64_t bit = 0;
        for (std::size_t i = 0; i < aps_.size(); ++i)
          if (aps_[i] == f->name) bit = std::uint64_t{1} << i;
        for (std::size_t i = 0; i < n_; ++i) r[i] = (letters_[i] & bit) != 0;
        break;
      }
      case Op::Not: { Vec x = eval(k[0]); for (std::size_t i = 0; i < n_; ++i) r[i] = !x[i]; break; }
      case Op::X: { Vec x = eval(k[0]); for (std::size_t i = 0; i < n_; ++i) r[i] = x[succ_[i]]; break; }
      case Op::F: { Vec x = eval(k[0]); r = fixpoint(false, [&](std::size_t i, const Vec& z) { return x[i] || z[succ_[i]]; }); break; }
      case Op::G: { Vec x = eval(k[0]); r = fixpoint(true, [&](std::size_t i, const Vec& z) { return x[i] && z[succ_[i]]; }); break; }
      case Op::And: case Op::Or: {
        const bool conj = f->op == Op::And;
        r.assign(n_, conj ? 1 : 0);
        for (ltl::Formula c : k) {
          Vec x = eval(c);
          for (std::size_t i = 0; i < n_; ++i) r[i] = conj ? (r[i] && x[i]) : (r[i] || x[i]);
        }
        break;
      }
      default: {
        Vec x = eval(k[0]), y = eval(k[1]);
        switch (f->op) {
          case Op::U: r = fixpoint(false, [&](std::size_t i, const Vec& z) { return y[i] || (x[i] && z[succ_[i]]); }); break;
          case Op::W: r = fixpoint(true, [&](std::size_t i, const Vec& z) { return y[i] || (x[i] && z[succ_[i]]); }); break;
          case Op::R: r = fixpoint(true, [&](std::size_t i, const Vec& z) { return y[i] && (x[i] || z[succ_[i]]); }); break;
          case Op::M: r = fixpoint(false, [&](std::size_t i, const Vec& z) { return y[i] && (x[i] || z[succ_[i]]); }); break;
          case Op::Implies: for (std::size_t i = 0; i < n_; ++i) r[i] = !x[i] || y[i]; break;
          case Op::Equiv: for (std::size_t i = 0; i < n_; ++i) r[i] = x[i] == y[i]; break;
          case Op::Xor: for (std::size_t i = 0; i < n_; ++i) r[i] = x[i] != y[i]; break;
          default: break;
        }
      }
    }
    return memo_.emplace(f, std::move(r)).first->second;
  }
};

/// A random formula of `size` nodes with every operator, built with the factories. A leaf
/// draws k in [0, leaf_choices): with `constants`, the last two values give true / false;
/// otherwise (and for every other k) the leaf is aps[k % |aps|].
inline ltl::Formula random_formula(std::mt19937& rng, int size, const std::vector<std::string>& aps,
                                   int leaf_choices, bool constants = true) {
  using ltl::Op;
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  if (size <= 1) {
    const int k = pick(leaf_choices);
    if (constants && k == leaf_choices - 2) return ltl::mk_true();
    if (constants && k == leaf_choices - 1) return ltl::mk_false();
    return ltl::mk_ap(aps[static_cast<std::size_t>(k) % aps.size()]);
  }
  static const Op unary[] = {Op::Not, Op::X, Op::F, Op::G};
  static const Op binary[] = {Op::U, Op::R, Op::W, Op::M, Op::And, Op::Or, Op::Implies, Op::Equiv, Op::Xor};
  if (size == 2 || pick(3) == 0) return ltl::mk_unary(unary[pick(4)], random_formula(rng, size - 1, aps, leaf_choices, constants));
  const int left = 1 + pick(size - 2);
  ltl::Formula l = random_formula(rng, left, aps, leaf_choices, constants);
  ltl::Formula r = random_formula(rng, size - 1 - left, aps, leaf_choices, constants);
  return ltl::mk_binary(binary[pick(9)], l, r);
}

}  // namespace mvltl::testing
