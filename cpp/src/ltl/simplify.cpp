#include "mvltl/ltl/simplify.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <unordered_map>

namespace mvltl::ltl {
namespace {

// Caches are per thread: formulas are global and immutable, so results are identical
// across threads and no lock is needed (the bindings release the GIL).
thread_local std::unordered_map<Formula, Formula> nnf_pos_cache, nnf_neg_cache, simp_cache, state_simp_cache;
// The variant of KeepEventualWeakUntil (simplify.hpp): a W e stays; its own caches.
thread_local bool keep_w = false;
thread_local std::unordered_map<Formula, Formula> simp_cache_kw, state_simp_cache_kw;
// State mode (simplify_state): conjuncts holding an eventuality are never dropped for being
// implied by another conjunct, unless a G conjunct re-checks them (see simplify.hpp).
thread_local bool state_mode = false;
thread_local std::unordered_map<Formula, bool> eventuality_cache;

bool has_eventuality(Formula f) {
  if (f->op == Op::U || f->op == Op::F || f->op == Op::M) return true;
  if (auto it = eventuality_cache.find(f); it != eventuality_cache.end()) return it->second;
  bool r = false;
  for (Formula k : f->kids) r = r || has_eventuality(k);
  eventuality_cache.emplace(f, r);
  return r;
}

// c is re-checked at every step by the conjunct d = G(... & c & ...).
bool tracked_by(Formula d, Formula c) {
  if (d->op != Op::G) return false;
  Formula x = d->kids[0];
  return x == c || (x->op == Op::And && std::find(x->kids.begin(), x->kids.end(), c) != x->kids.end());
}
thread_local std::map<std::pair<std::uint32_t, std::uint32_t>, bool> implies_cache;

Formula T() { return mk_true(); }
Formula FF() { return mk_false(); }
Formula mkF(Formula f) { return mk_unary(Op::F, f); }
Formula mkG(Formula f) { return mk_unary(Op::G, f); }
Formula mkX(Formula f) { return mk_unary(Op::X, f); }
Formula mk2(Op op, Formula a, Formula b) { return mk_binary(op, a, b); }
Formula lhs(Formula f) { return f->kids[0]; }
Formula rhs(Formula f) { return f->kids[1]; }

Formula nnf_rec(Formula f, bool neg) {
  auto& cache = neg ? nnf_neg_cache : nnf_pos_cache;
  if (auto it = cache.find(f); it != cache.end()) return it->second;
  const auto& k = f->kids;
  auto pos = [](Formula g) { return nnf_rec(g, false); };
  auto ng = [](Formula g) { return nnf_rec(g, true); };
  auto map_kids = [&](bool n) {
    std::vector<Formula> out;
    for (Formula c : k) out.push_back(nnf_rec(c, n));
    return out;
  };
  Formula r = nullptr;
  switch (f->op) {
    case Op::True: r = neg ? FF() : T(); break;
    case Op::False: r = neg ? T() : FF(); break;
    case Op::Ap: r = neg ? mk_not(f) : f; break;
    case Op::Not: r = nnf_rec(k[0], !neg); break;
    case Op::X: r = mkX(nnf_rec(k[0], neg)); break;
    case Op::F: r = neg ? mkG(ng(k[0])) : mkF(pos(k[0])); break;
    case Op::G: r = neg ? mkF(ng(k[0])) : mkG(pos(k[0])); break;
    case Op::U: r = neg ? mk2(Op::R, ng(k[0]), ng(k[1])) : mk2(Op::U, pos(k[0]), pos(k[1])); break;
    case Op::R: r = neg ? mk2(Op::U, ng(k[0]), ng(k[1])) : mk2(Op::R, pos(k[0]), pos(k[1])); break;
    case Op::W: r = neg ? mk2(Op::M, ng(k[0]), ng(k[1])) : mk2(Op::W, pos(k[0]), pos(k[1])); break;
    case Op::M: r = neg ? mk2(Op::W, ng(k[0]), ng(k[1])) : mk2(Op::M, pos(k[0]), pos(k[1])); break;
    case Op::And: r = neg ? mk_or(map_kids(true)) : mk_and(map_kids(false)); break;
    case Op::Or: r = neg ? mk_and(map_kids(true)) : mk_or(map_kids(false)); break;
    case Op::Implies:  // a -> b = !a | b
      r = neg ? mk_and(pos(k[0]), ng(k[1])) : mk_or(ng(k[0]), pos(k[1]));
      break;
    case Op::Equiv: case Op::Xor: {
      const bool equiv = (f->op == Op::Equiv) != neg;
      r = equiv ? mk_or(mk_and(pos(k[0]), pos(k[1])), mk_and(ng(k[0]), ng(k[1])))
                : mk_or(mk_and(pos(k[0]), ng(k[1])), mk_and(ng(k[0]), pos(k[1])));
      break;
    }
  }
  cache.emplace(f, r);
  return r;
}

bool implies_rec(Formula a, Formula b);

bool any_kid(Formula f, const std::function<bool(Formula)>& p) { return std::any_of(f->kids.begin(), f->kids.end(), p); }
bool all_kids(Formula f, const std::function<bool(Formula)>& p) { return std::all_of(f->kids.begin(), f->kids.end(), p); }

bool implies_uncached(Formula a, Formula b) {
  if (a == b || b->op == Op::True || a->op == Op::False) return true;
  if (b->op == Op::False || a->op == Op::True) return false;
  if (b->op == Op::Or && any_kid(b, [&](Formula k) { return implies_rec(a, k); })) return true;
  if (a->op == Op::And && any_kid(a, [&](Formula k) { return implies_rec(k, b); })) return true;
  if (b->op == Op::And) return all_kids(b, [&](Formula k) { return implies_rec(a, k); });
  if (a->op == Op::Or) return all_kids(a, [&](Formula k) { return implies_rec(k, b); });
  switch (b->op) {
    case Op::F:
      if (implies_rec(a, lhs(b))) return true;
      if (a->op == Op::F && implies_rec(lhs(a), lhs(b))) return true;
      break;
    case Op::G:
      if (a->op == Op::G && implies_rec(lhs(a), lhs(b))) return true;
      if (a->universal && implies_rec(a, lhs(b))) return true;
      break;
    case Op::U:
      if (implies_rec(a, rhs(b))) return true;
      if (a->op == Op::U && implies_rec(lhs(a), lhs(b)) && implies_rec(rhs(a), rhs(b))) return true;
      break;
    case Op::R:
      if (a->op == Op::R && implies_rec(lhs(a), lhs(b)) && implies_rec(rhs(a), rhs(b))) return true;
      if (a->op == Op::G && implies_rec(lhs(a), rhs(b))) return true;
      if (implies_rec(a, lhs(b)) && implies_rec(a, rhs(b))) return true;
      break;
    case Op::W:
      if (implies_rec(a, rhs(b))) return true;
      if ((a->op == Op::W || a->op == Op::U) && implies_rec(lhs(a), lhs(b)) && implies_rec(rhs(a), rhs(b))) return true;
      if (a->op == Op::G && implies_rec(lhs(a), lhs(b))) return true;
      break;
    case Op::M:
      if (implies_rec(a, lhs(b)) && implies_rec(a, rhs(b))) return true;
      if (a->op == Op::M && implies_rec(lhs(a), lhs(b)) && implies_rec(rhs(a), rhs(b))) return true;
      break;
    case Op::X:
      if (a->op == Op::X && implies_rec(lhs(a), lhs(b))) return true;
      if (a->universal && implies_rec(a, lhs(b))) return true;
      break;
    default: break;
  }
  switch (a->op) {
    case Op::G: return implies_rec(lhs(a), b);
    case Op::X: return b->eventual && implies_rec(lhs(a), b);
    case Op::F: return b->eventual && implies_rec(lhs(a), b);
    case Op::U:
      return (implies_rec(lhs(a), b) && implies_rec(rhs(a), b)) || (b->eventual && implies_rec(rhs(a), b));
    case Op::R: case Op::M: return implies_rec(rhs(a), b);
    case Op::W: return implies_rec(lhs(a), b) && implies_rec(rhs(a), b);
    default: return false;
  }
}

bool implies_rec(Formula a, Formula b) {
  const auto key = std::make_pair(a->id, b->id);
  if (auto it = implies_cache.find(key); it != implies_cache.end()) return it->second;
  const bool r = implies_uncached(a, b);
  implies_cache.emplace(key, r);
  return r;
}

Formula simp(Formula f);

// Splits `kids` by a predicate.
void partition(const std::vector<Formula>& kids, bool (*pred)(Formula), std::vector<Formula>& yes,
               std::vector<Formula>& no) {
  for (Formula k : kids) (pred(k) ? yes : no).push_back(k);
}
bool is_eventual(Formula f) { return f->eventual; }
bool is_universal(Formula f) { return f->universal; }
bool is_susp(Formula f) { return is_suspendable(f); }

Formula rewrite_F(Formula x) {
  if (x->eventual) return x;                                            // F e = e
  switch (x->op) {
    case Op::X: return simp(mkX(mkF(lhs(x))));                          // F X a = X F a
    case Op::U: return simp(mkF(rhs(x)));                               // F(a U b) = F b
    case Op::M: return simp(mkF(mk_and(lhs(x), rhs(x))));                // F(a M b) = F(a & b)
    case Op::And: {                                                     // F(a & s) = F a & s
      std::vector<Formula> s, rest;
      partition(x->kids, is_susp, s, rest);
      if (!s.empty()) { s.push_back(mkF(mk_and(rest))); return simp(mk_and(s)); }
      break;
    }
    case Op::Or: {                                                      // F(F a | b) = F(a | b)
      bool changed = false;
      std::vector<Formula> kids;
      for (Formula k : x->kids) {
        if (k->op == Op::F) { kids.push_back(lhs(k)); changed = true; }
        else kids.push_back(k);
      }
      if (changed) return simp(mkF(mk_or(kids)));
      break;
    }
    case Op::G: {
      Formula y = lhs(x);
      if (y->op == Op::Or) {                    // F G(a | u) = F G a | F u ; F G(a | e) = F G a | G e
        std::vector<Formula> u, rest, out;
        partition(y->kids, is_universal, u, rest);
        std::vector<Formula> e, rest2;
        partition(rest, is_eventual, e, rest2);
        if (!u.empty() || !e.empty()) {
          for (Formula k : u) out.push_back(mkF(k));
          for (Formula k : e) out.push_back(mkG(k));
          out.push_back(mkF(mkG(mk_or(rest2))));
          return simp(mk_or(out));
        }
      }
      break;
    }
    default: break;
  }
  return mkF(x);
}

Formula rewrite_G(Formula x) {
  if (x->universal) return x;                                           // G u = u
  switch (x->op) {
    case Op::X: return simp(mkX(mkG(lhs(x))));                          // G X a = X G a
    case Op::R: return simp(mkG(rhs(x)));                               // G(a R b) = G b
    case Op::W: return simp(mkG(mk_or(lhs(x), rhs(x))));                 // G(a W b) = G(a | b)
    case Op::And: {                                                     // G(a & G b) = G(a & b); G(a & e) = G a & G e
      std::vector<Formula> e, rest;
      partition(x->kids, is_eventual, e, rest);
      bool changed = false;
      std::vector<Formula> inner;
      for (Formula k : rest) {
        if (k->op == Op::G) { inner.push_back(lhs(k)); changed = true; }
        else inner.push_back(k);
      }
      if (!e.empty() || changed) {
        std::vector<Formula> out;
        for (Formula k : e) out.push_back(mkG(k));
        out.push_back(mkG(mk_and(inner)));
        return simp(mk_and(out));
      }
      break;
    }
    case Op::Or: {                                                      // G(a | s) = G a | s
      std::vector<Formula> s, rest;
      partition(x->kids, is_susp, s, rest);
      if (!s.empty()) { s.push_back(mkG(mk_or(rest))); return simp(mk_or(s)); }
      break;
    }
    case Op::F: {
      Formula y = lhs(x);
      if (y->op == Op::And) {                  // G F(a & e) = G F a & G e ; G F(a & u) = G F a & F u
        std::vector<Formula> e, rest;
        partition(y->kids, is_eventual, e, rest);
        std::vector<Formula> u, rest2;
        partition(rest, is_universal, u, rest2);
        if (!e.empty() || !u.empty()) {
          std::vector<Formula> out;
          for (Formula k : e) out.push_back(mkG(k));
          for (Formula k : u) out.push_back(mkF(k));
          out.push_back(mkG(mkF(mk_and(rest2))));
          return simp(mk_and(out));
        }
      }
      break;
    }
    default: break;
  }
  return mkG(x);
}

// X a U X b = X(a U b), and the same for R, W, M; a suspendable side s counts as X s (s = X s),
// so GF a U X b = X(GF a U b) (Spot's simplifier does this: it makes sejk-f's X-chains one
// chain in front instead of one per operand).
bool hoists_x(Formula a, Formula b) {
  auto x_like = [](Formula f) { return f->op == Op::X || is_suspendable(f); };
  return x_like(a) && x_like(b) && (a->op == Op::X || b->op == Op::X);
}
Formula strip_x(Formula f) { return f->op == Op::X ? lhs(f) : f; }

// b without its disjunct (conj: conjunct) G a (F a), or nullptr when b has none; `whole` is set
// when b is G a (F a) itself. For a U (b | G a) = a W b and its duals (Spot's rules).
Formula without_kid(Formula b, Op op, Op wrap, Formula a, bool& whole) {
  whole = false;
  if (b->op == wrap && lhs(b) == a) {
    whole = true;
    return nullptr;
  }
  if (b->op != op) return nullptr;
  std::vector<Formula> rest;
  bool found = false;
  for (Formula k : b->kids) {
    if (!found && k->op == wrap && lhs(k) == a) found = true;
    else rest.push_back(k);
  }
  if (!found) return nullptr;
  return op == Op::Or ? mk_or(rest) : mk_and(rest);
}

Formula rewrite_U(Formula a, Formula b) {
  if (b->eventual) return b;                                            // a U e = e
  if (b->op == Op::U && lhs(b) == a) return b;                          // a U (a U b) = a U b
  if (a->op == Op::U && rhs(a) == b) return a;                          // (a U b) U b = a U b
  bool whole = false;
  if (Formula rest = without_kid(b, Op::Or, Op::G, a, whole)) return simp(mk2(Op::W, a, rest));  // a U (b | G a) = a W b
  if (whole) return b;                                                  // a U G a = G a
  if (implies_rec(a, b)) return b;
  if (hoists_x(a, b)) return simp(mkX(mk2(Op::U, strip_x(a), strip_x(b))));
  return mk2(Op::U, a, b);
}

Formula rewrite_R(Formula a, Formula b) {
  if (b->universal) return b;                                           // a R u = u
  if (b->op == Op::R && lhs(b) == a) return b;
  if (a->op == Op::R && rhs(a) == b) return a;
  bool whole = false;
  if (Formula rest = without_kid(b, Op::And, Op::F, a, whole)) return simp(mk2(Op::M, a, rest));  // a R (b & F a) = a M b
  if (whole) return b;                                                  // a R F a = F a
  if (implies_rec(b, a)) return b;
  if (hoists_x(a, b)) return simp(mkX(mk2(Op::R, strip_x(a), strip_x(b))));
  return mk2(Op::R, a, b);
}

Formula rewrite_W(Formula a, Formula b) {
  if (implies_rec(a, b)) return b;
  if (a->universal) return simp(mk_or(a, b));                           // u W b = u | b
  if (b->eventual && !keep_w) return simp(mk_or(mkG(a), b));            // a W e = G a | e
  if (b->op == Op::W && lhs(b) == a) return b;
  bool whole = false;
  if (Formula rest = without_kid(b, Op::Or, Op::G, a, whole)) return simp(mk2(Op::W, a, rest));  // a W (b | G a) = a W b
  if (whole) return b;                                                  // a W G a = G a
  if (hoists_x(a, b)) return simp(mkX(mk2(Op::W, strip_x(a), strip_x(b))));
  return mk2(Op::W, a, b);
}

Formula rewrite_M(Formula a, Formula b) {
  if (implies_rec(b, a)) return b;
  if (a->eventual) return simp(mk_and(a, b));                           // e M b = e & b
  if (b->op == Op::M && lhs(b) == a) return b;
  bool whole = false;
  if (Formula rest = without_kid(b, Op::And, Op::F, a, whole)) return simp(mk2(Op::M, a, rest));  // a M (b & F a) = a M b
  if (whole) return b;                                                  // a M F a = F a
  if (hoists_x(a, b)) return simp(mkX(mk2(Op::M, strip_x(a), strip_x(b))));
  return mk2(Op::M, a, b);
}

// Drops children made redundant by another child: for And a child implied by another,
// for Or a child that implies another. Returns the absorbing constant on a contradiction
// (And) or tautology (Or) between two small children.
std::vector<Formula> drop_redundant(const std::vector<Formula>& kids, bool conj, bool& absorbed) {
  std::vector<Formula> kept;
  std::vector<bool> dropped(kids.size(), false);
  for (std::size_t i = 0; i < kids.size(); ++i) {
    for (std::size_t j = 0; j < kids.size() && !dropped[i]; ++j) {
      if (i == j || dropped[j]) continue;
      if (conj && state_mode && has_eventuality(kids[i])) {
        if (tracked_by(kids[j], kids[i])) dropped[i] = true;
        continue;
      }
      if (conj ? implies_rec(kids[j], kids[i]) : implies_rec(kids[i], kids[j])) dropped[i] = true;
    }
  }
  for (std::size_t i = 0; i < kids.size(); ++i)
    if (!dropped[i]) kept.push_back(kids[i]);
  absorbed = false;
  for (std::size_t i = 0; i < kept.size() && !absorbed; ++i) {
    if (kept[i]->size > 16) continue;
    Formula neg = nnf_rec(kept[i], true);
    for (std::size_t j = 0; j < kept.size() && !absorbed; ++j)
      if (i != j && kept[j]->size <= 16 && (conj ? implies_rec(kept[j], neg) : implies_rec(neg, kept[j])))
        absorbed = true;
  }
  return kept;
}

Formula rewrite_nary(Op op, const std::vector<Formula>& kids_in) {
  const bool conj = op == Op::And;
  bool absorbed = false;
  std::vector<Formula> kids = drop_redundant(kids_in, conj, absorbed);
  if (absorbed) return conj ? FF() : T();
  // G b | (a M b) = a R b and G a | (a U b) = a W b (Spot's basic rules), G b | F(!b & e) = b W (!b & e).
  if (!conj) {
    for (std::size_t i = 0; i < kids.size(); ++i) {
      if (kids[i]->op != Op::G) continue;
      Formula g = lhs(kids[i]);
      for (std::size_t j = 0; j < kids.size(); ++j) {
        Formula k = kids[j];
        Formula merged = nullptr;
        if (k->op == Op::M && rhs(k) == g) merged = mk2(Op::R, lhs(k), g);
        else if (k->op == Op::U && lhs(k) == g) merged = mk2(Op::W, g, rhs(k));
        else if (k->op == Op::F && lhs(k)->op == Op::And) {
          // G b | F(!b & e) = b W (!b & e) for e eventual (session 9): if b fails, it fails first
          // at some k no later than the j where !b & e holds, and e at j means e at k (e = F e).
          const Formula not_g = nnf_rec(g, true);
          bool has_not_g = false, rest_eventual = true;
          for (Formula c : lhs(k)->kids) {
            if (c == not_g) has_not_g = true;
            else if (!c->eventual) rest_eventual = false;
          }
          if (has_not_g && rest_eventual) merged = mk2(Op::W, g, lhs(k));
        }
        if (!merged) continue;
        std::vector<Formula> rest;
        for (std::size_t m = 0; m < kids.size(); ++m)
          if (m != i && m != j) rest.push_back(kids[m]);
        rest.push_back(merged);
        return simp(mk_or(rest));
      }
    }
  }
  // Group children that merge under one operator.
  std::vector<Formula> out, xs, gs_or_fs, gfs, fgs;
  std::map<Formula, std::vector<Formula>> same_rhs_u, same_lhs_r;  // And: U with one rhs, R with one lhs
  for (Formula k : kids) {
    if (k->op == Op::X) xs.push_back(lhs(k));
    else if (conj && k->op == Op::G && !lhs(k)->eventual) gs_or_fs.push_back(lhs(k));    // G a & G b = G(a & b)
    else if (!conj && k->op == Op::F) gs_or_fs.push_back(lhs(k));                          // F a | F b = F(a | b)
    else if (!conj && k->op == Op::G && lhs(k)->op == Op::F) gfs.push_back(lhs(lhs(k)));   // GF a | GF b = GF(a | b)
    else if (conj && k->op == Op::F && lhs(k)->op == Op::G) fgs.push_back(lhs(lhs(k)));    // FG a & FG b = FG(a & b)
    else if (conj && k->op == Op::U) same_rhs_u[rhs(k)].push_back(lhs(k));
    else if (conj && k->op == Op::R) same_lhs_r[lhs(k)].push_back(rhs(k));
    else if (!conj && k->op == Op::U) same_lhs_r[lhs(k)].push_back(rhs(k));                // a U b | a U c = a U (b | c)
    else if (!conj && k->op == Op::R) same_rhs_u[rhs(k)].push_back(lhs(k));                // a R c | b R c = (a | b) R c
    else out.push_back(k);
  }
  // In an Or with at least one F, eventual children join it: e | F b = F(e | b) (h1 of the anchors).
  if (!conj && !gs_or_fs.empty()) {
    std::vector<Formula> rest;
    for (Formula k : out) (k->eventual && !k->boolean ? gs_or_fs : rest).push_back(k);
    for (Formula k : gfs) gs_or_fs.push_back(mkG(mkF(k)));
    gfs.clear();
    out = rest;
  }
  auto join = [&](const std::vector<Formula>& v) { return conj ? mk_and(v) : mk_or(v); };
  bool changed = false;
  if (xs.size() > 1) changed = true;
  if (!xs.empty()) out.push_back(mkX(join(xs)));
  if (gs_or_fs.size() > 1) changed = true;
  if (!gs_or_fs.empty()) out.push_back(conj ? mkG(mk_and(gs_or_fs)) : mkF(mk_or(gs_or_fs)));
  if (gfs.size() > 1) changed = true;
  if (!gfs.empty()) out.push_back(mkG(mkF(mk_or(gfs))));
  if (fgs.size() > 1) changed = true;
  if (!fgs.empty()) out.push_back(mkF(mkG(mk_and(fgs))));
  for (auto& [r, ls] : same_rhs_u) {
    if (ls.size() > 1) changed = true;
    out.push_back(conj ? mk2(Op::U, mk_and(ls), r) : mk2(Op::R, mk_or(ls), r));
  }
  for (auto& [l, rs] : same_lhs_r) {
    if (rs.size() > 1) changed = true;
    out.push_back(conj ? mk2(Op::R, l, mk_and(rs)) : mk2(Op::U, l, mk_or(rs)));
  }
  Formula r = join(out);
  if (changed || kids.size() != kids_in.size()) return simp(r);
  return r;
}

thread_local int simp_depth = 0;

Formula simp(Formula f) {
  auto& cache = keep_w ? (state_mode ? state_simp_cache_kw : simp_cache_kw) : (state_mode ? state_simp_cache : simp_cache);
  if (auto it = cache.find(f); it != cache.end()) return it->second;
  if (!f->nnf) return simp(nnf_rec(f, false));
  // Deep recursion guard: past this depth we stop rewriting (still a correct formula).
  if (simp_depth > 4000) return f;
  ++simp_depth;
  std::vector<Formula> k;
  for (Formula c : f->kids) k.push_back(simp(c));
  Formula r = f;
  switch (f->op) {
    case Op::X: r = is_suspendable(k[0]) ? k[0] : mkX(k[0]); break;     // X s = s
    case Op::F: r = rewrite_F(k[0]); break;
    case Op::G: r = rewrite_G(k[0]); break;
    case Op::U: r = rewrite_U(k[0], k[1]); break;
    case Op::R: r = rewrite_R(k[0], k[1]); break;
    case Op::W: r = rewrite_W(k[0], k[1]); break;
    case Op::M: r = rewrite_M(k[0], k[1]); break;
    case Op::And: case Op::Or: {
      Formula joined = f->op == Op::And ? mk_and(k) : mk_or(k);
      r = joined->op == f->op ? rewrite_nary(f->op, joined->kids) : (joined == f ? f : simp(joined));
      break;
    }
    default: break;
  }
  --simp_depth;
  cache.emplace(f, r);
  return r;
}

}  // namespace

Formula nnf(Formula f) { return nnf_rec(f, false); }

Formula simplify(Formula f) {
  Formula cur = simp(nnf(f));
  for (int pass = 0; pass < 4; ++pass) {  // the rules normalise; a couple of passes reach the fixpoint
    Formula next = simp(cur);
    if (next == cur) break;
    cur = next;
  }
  return cur;
}

Formula simplify_state(Formula f) {
  struct ModeGuard {
    bool saved = state_mode;
    ModeGuard() { state_mode = true; }
    ~ModeGuard() { state_mode = saved; }
  } guard;
  return simplify(f);
}

bool implies(Formula a, Formula b) { return implies_rec(a, b); }

KeepEventualWeakUntil::KeepEventualWeakUntil() : saved_(keep_w) { keep_w = true; }
KeepEventualWeakUntil::~KeepEventualWeakUntil() { keep_w = saved_; }

}  // namespace mvltl::ltl
