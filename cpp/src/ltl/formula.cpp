#include "mvltl/ltl/formula.hpp"

#include <algorithm>
#include <deque>
#include <functional>
#include <mutex>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace mvltl::ltl {
namespace {

struct Key {
  Op op;
  const std::vector<Formula>* kids;
  const std::string* name;
};

struct NodeHash {
  using is_transparent = void;
  static std::size_t mix(Op op, const std::vector<Formula>& kids, const std::string& name) {
    std::size_t h = std::hash<std::string>()(name) ^ (static_cast<std::size_t>(op) * 0x9e3779b97f4a7c15ULL);
    for (Formula k : kids) h = (h ^ k->id) * 0x100000001b3ULL + 0x9e37;
    return h;
  }
  std::size_t operator()(const Node* n) const { return mix(n->op, n->kids, n->name); }
  std::size_t operator()(const Key& k) const { return mix(k.op, *k.kids, *k.name); }
};
struct NodeEq {
  using is_transparent = void;
  static bool eq(Op a, const std::vector<Formula>& ka, const std::string& na, Op b,
                 const std::vector<Formula>& kb, const std::string& nb) {
    return a == b && ka == kb && na == nb;
  }
  bool operator()(const Node* a, const Node* b) const { return eq(a->op, a->kids, a->name, b->op, b->kids, b->name); }
  bool operator()(const Key& a, const Node* b) const { return eq(a.op, *a.kids, *a.name, b->op, b->kids, b->name); }
  bool operator()(const Node* a, const Key& b) const { return eq(a->op, a->kids, a->name, b.op, *b.kids, *b.name); }
};

// The intern table. std::deque keeps node addresses stable while it grows.
struct Table {
  std::mutex mutex;
  std::deque<Node> storage;
  std::unordered_map<std::size_t, std::vector<const Node*>> index;  // hash -> nodes (C++17: no heterogeneous find)
};
Table& table() {
  static Table* t = new Table();  // never destroyed: formulas may outlive static destructors
  return *t;
}

// Syntactic classes of the temporal hierarchy (Černá & Pelánek 2003; the rules of Spot's
// formula.cc). The "holding" side of an until-like operator may be an obligation when the
// side it waits for is a guarantee (strong operators) or the holding side is a safety and the
// awaited one an obligation (weak operators).
void classify_hierarchy(Node& n) {
  const auto& k = n.kids;
  auto all = [&](bool Node::*field) {
    return std::all_of(k.begin(), k.end(), [&](Formula c) { return c->*field; });
  };
  if (n.boolean) {
    n.safety = n.guarantee = n.obligation = true;
    return;
  }
  n.safety = n.guarantee = n.obligation = false;
  switch (n.op) {
    case Op::True: case Op::False: case Op::Ap: break;  // boolean
    case Op::Not:  // ¬safety is a guarantee and back
      n.safety = k[0]->guarantee;
      n.guarantee = k[0]->safety;
      n.obligation = k[0]->obligation;
      break;
    case Op::X: n.safety = k[0]->safety; n.guarantee = k[0]->guarantee; n.obligation = k[0]->obligation; break;
    case Op::F: n.guarantee = n.obligation = k[0]->guarantee; break;
    case Op::G: n.safety = n.obligation = k[0]->safety; break;
    case Op::U:  // obligation U guarantee
      n.guarantee = k[0]->guarantee && k[1]->guarantee;
      n.obligation = k[0]->obligation && k[1]->guarantee;
      break;
    case Op::M:  // guarantee M obligation (= obligation U guarantee with the sides swapped)
      n.guarantee = k[0]->guarantee && k[1]->guarantee;
      n.obligation = k[0]->guarantee && k[1]->obligation;
      break;
    case Op::R:  // obligation R safety, the dual of U
      n.safety = k[0]->safety && k[1]->safety;
      n.obligation = k[0]->obligation && k[1]->safety;
      break;
    case Op::W:  // safety W obligation, the dual of M
      n.safety = k[0]->safety && k[1]->safety;
      n.obligation = k[0]->safety && k[1]->obligation;
      break;
    case Op::And: case Op::Or:
      n.safety = all(&Node::safety);
      n.guarantee = all(&Node::guarantee);
      n.obligation = all(&Node::obligation);
      break;
    case Op::Implies:  // ¬a | b
      n.safety = k[0]->guarantee && k[1]->safety;
      n.guarantee = k[0]->safety && k[1]->guarantee;
      n.obligation = k[0]->obligation && k[1]->obligation;
      break;
    case Op::Equiv: case Op::Xor: n.obligation = all(&Node::obligation); break;
  }
  n.obligation = n.obligation || n.safety || n.guarantee;
}

void classify(Node& n) {
  const auto& k = n.kids;
  auto all = [&](bool Node::*field) {
    return std::all_of(k.begin(), k.end(), [&](Formula c) { return c->*field; });
  };
  n.size = 1;
  for (Formula c : k) n.size = std::min<std::uint32_t>(n.size + c->size, 1u << 30);
  n.boolean = all(&Node::boolean) && (n.op <= Op::Not || n.op >= Op::Implies);
  n.nnf = all(&Node::nnf) && n.op != Op::Implies && n.op != Op::Equiv && n.op != Op::Xor &&
          (n.op != Op::Not || k[0]->op == Op::Ap);
  switch (n.op) {
    case Op::True: case Op::False: n.eventual = n.universal = true; break;
    case Op::Ap: case Op::Not: n.eventual = n.universal = false; break;
    case Op::X: n.eventual = k[0]->eventual; n.universal = k[0]->universal; break;
    case Op::F: n.eventual = true; n.universal = k[0]->universal; break;
    case Op::G: n.eventual = k[0]->eventual; n.universal = true; break;
    // a U e == e and a R u == u (simplify.cpp), so these keep the class of the right side.
    // Also a U u is universal and a R e eventual (session 9): if a U u holds at i (u from k on),
    // it holds at every j <= k by the same k and at every j > k because u does (u = G u); if
    // a R e holds at i, e holds at i, hence at every j < i (e = F e), so a R e holds at 0, and
    // at every j < i. Dually a W b is eventual and a M b universal when both sides are.
    case Op::U: case Op::M: n.eventual = k[1]->eventual || (n.op == Op::U && k[0]->op == Op::True);
      n.universal = n.op == Op::U ? k[1]->universal : k[0]->universal && k[1]->universal;
      break;
    case Op::R: case Op::W: n.universal = k[1]->universal;
      n.eventual = n.op == Op::R ? k[1]->eventual : k[0]->eventual && k[1]->eventual;
      if (n.op == Op::W) n.universal = k[0]->universal && k[1]->universal;
      break;
    case Op::And: case Op::Or: n.eventual = all(&Node::eventual); n.universal = all(&Node::universal); break;
    case Op::Implies: case Op::Equiv: case Op::Xor: n.eventual = n.universal = false; break;
  }
  classify_hierarchy(n);
}

Formula intern(Op op, std::vector<Formula> kids, std::string name = {}) {
  Table& t = table();
  std::lock_guard<std::mutex> lock(t.mutex);
  const Key key{op, &kids, &name};
  const std::size_t h = NodeHash()(key);
  auto& bucket = t.index[h];
  for (const Node* n : bucket)
    if (NodeEq()(key, n)) return n;
  Node& n = t.storage.emplace_back();
  n.op = op;
  n.id = static_cast<std::uint32_t>(t.storage.size());
  n.kids = std::move(kids);
  n.name = std::move(name);
  classify(n);
  bucket.push_back(&n);
  return &n;
}

bool by_structure(Formula a, Formula b) { return compare(a, b) < 0; }

// Shared by mk_and / mk_or: `absorbing` is False for And, True for Or.
Formula mk_nary(Op op, std::vector<Formula> fs) {
  const Op absorbing = op == Op::And ? Op::False : Op::True;
  const Op neutral = op == Op::And ? Op::True : Op::False;
  std::vector<Formula> flat;
  flat.reserve(fs.size());
  for (Formula f : fs) {
    if (f->op == op) flat.insert(flat.end(), f->kids.begin(), f->kids.end());
    else if (f->op == absorbing) return f;
    else if (f->op != neutral) flat.push_back(f);
  }
  std::sort(flat.begin(), flat.end(), by_structure);
  flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
  // x & !x = false, x | !x = true (only literals: cheap and always valid).
  for (Formula f : flat)
    if (f->op == Op::Not && std::binary_search(flat.begin(), flat.end(), f->kids[0], by_structure))
      return absorbing == Op::False ? mk_false() : mk_true();
  if (flat.empty()) return neutral == Op::True ? mk_true() : mk_false();
  if (flat.size() == 1) return flat[0];
  return intern(op, std::move(flat));
}

}  // namespace

int compare(Formula a, Formula b) {
  if (a == b) return 0;
  // Literals first, by AP name, the positive one before its negation.
  const bool la = is_literal(a), lb = is_literal(b);
  if (la != lb) return la ? -1 : 1;
  if (la) {
    const std::string& na = a->op == Op::Ap ? a->name : a->kids[0]->name;
    const std::string& nb = b->op == Op::Ap ? b->name : b->kids[0]->name;
    if (const int c = na.compare(nb); c != 0) return c;
    return a->op == Op::Ap ? -1 : 1;  // same name, a != b: one of them is the negation
  }
  if (a->op != b->op) return a->op < b->op ? -1 : 1;
  if (const int c = a->name.compare(b->name); c != 0) return c;
  const std::size_t n = std::min(a->kids.size(), b->kids.size());
  for (std::size_t i = 0; i < n; ++i)
    if (const int c = compare(a->kids[i], b->kids[i]); c != 0) return c;
  if (a->kids.size() != b->kids.size()) return a->kids.size() < b->kids.size() ? -1 : 1;
  return 0;  // unreachable for interned nodes: equal structure is the same node
}

Formula mk_true() { static Formula t = intern(Op::True, {}); return t; }
Formula mk_false() { static Formula f = intern(Op::False, {}); return f; }
Formula mk_ap(const std::string& name) { return intern(Op::Ap, {}, name); }

Formula mk_not(Formula f) {
  switch (f->op) {
    case Op::True: return mk_false();
    case Op::False: return mk_true();
    case Op::Not: return f->kids[0];
    default: return intern(Op::Not, {f});
  }
}

Formula mk_unary(Op op, Formula f) {
  switch (op) {
    case Op::Not: return mk_not(f);
    case Op::X:
      if (f->op == Op::True || f->op == Op::False) return f;
      return intern(Op::X, {f});
    case Op::F: case Op::G:
      if (f->op == Op::True || f->op == Op::False || f->op == op) return f;
      return intern(op, {f});
    default: throw std::invalid_argument("mk_unary: not a unary operator");
  }
}

Formula mk_binary(Op op, Formula a, Formula b) {
  const Formula T = mk_true(), Fa = mk_false();
  switch (op) {
    case Op::And: return mk_and(a, b);
    case Op::Or: return mk_or(a, b);
    case Op::U:
      if (b == T || b == Fa || a == Fa || a == b) return b;
      if (a == T) return mk_unary(Op::F, b);
      break;
    case Op::R:
      if (b == T || b == Fa || a == T || a == b) return b;
      if (a == Fa) return mk_unary(Op::G, b);
      break;
    case Op::W:
      if (b == T || a == Fa || a == b) return b;
      if (a == T) return T;
      if (b == Fa) return mk_unary(Op::G, a);
      break;
    case Op::M:
      if (b == Fa || a == T || a == b) return b;
      if (a == Fa) return Fa;
      if (b == T) return mk_unary(Op::F, a);
      break;
    case Op::Implies:
      if (a == T) return b;
      if (a == Fa || b == T) return T;
      if (b == Fa) return mk_not(a);
      if (a == b) return T;
      break;
    case Op::Equiv:
      if (a == b) return T;
      if (a == T) return b;
      if (b == T) return a;
      if (a == Fa) return mk_not(b);
      if (b == Fa) return mk_not(a);
      if (precedes(b, a)) std::swap(a, b);  // commutative: one representative
      break;
    case Op::Xor:
      if (a == b) return Fa;
      if (a == Fa) return b;
      if (b == Fa) return a;
      if (a == T) return mk_not(b);
      if (b == T) return mk_not(a);
      if (precedes(b, a)) std::swap(a, b);
      break;
    default: throw std::invalid_argument("mk_binary: not a binary operator");
  }
  return intern(op, {a, b});
}

Formula mk_and(std::vector<Formula> fs) { return mk_nary(Op::And, std::move(fs)); }
Formula mk_or(std::vector<Formula> fs) { return mk_nary(Op::Or, std::move(fs)); }

std::vector<std::string> atomic_propositions(Formula f) {
  std::set<std::string> names;
  std::unordered_set<Formula> seen;
  std::vector<Formula> todo{f};
  while (!todo.empty()) {
    Formula g = todo.back();
    todo.pop_back();
    if (!seen.insert(g).second) continue;
    if (g->op == Op::Ap) names.insert(g->name);
    for (Formula k : g->kids) todo.push_back(k);
  }
  return {names.begin(), names.end()};
}

}  // namespace mvltl::ltl
