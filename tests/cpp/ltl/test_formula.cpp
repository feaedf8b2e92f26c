// Hash-consed formulas (ltl/formula.hpp): structural sharing, the cheap identities the
// factory functions apply, and the syntactic classes computed at construction.
#include "mvltl/ltl/formula.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "mvltl/ltl/parser.hpp"

using namespace mvltl::ltl;

namespace {

Formula a() { return mk_ap("a"); }
Formula b() { return mk_ap("b"); }
Formula c() { return mk_ap("c"); }
Formula F(Formula f) { return mk_unary(Op::F, f); }
Formula G(Formula f) { return mk_unary(Op::G, f); }
Formula X(Formula f) { return mk_unary(Op::X, f); }
Formula bin(Op op, Formula l, Formula r) { return mk_binary(op, l, r); }

}  // namespace

TEST_CASE("equal structure gives the same pointer", "[ltl][formula]") {
  CHECK(mk_ap("a") == mk_ap("a"));
  CHECK(mk_ap("a") != mk_ap("b"));
  CHECK(mk_true() == mk_true());
  CHECK(mk_false() == mk_false());
  CHECK(mk_true() != mk_false());
  CHECK(mk_not(a()) == mk_not(a()));
  CHECK(F(G(a())) == F(G(a())));
  CHECK(F(G(a())) != G(F(a())));
  CHECK(bin(Op::U, a(), b()) == bin(Op::U, a(), b()));
  CHECK(bin(Op::U, a(), b()) != bin(Op::U, b(), a()));  // U is not commutative
  CHECK(bin(Op::R, a(), b()) != bin(Op::U, a(), b()));
  // Deep structure built twice, through the factory and through the parser.
  Formula f1 = bin(Op::U, mk_and(a(), X(b())), G(mk_or(c(), mk_not(a()))));
  Formula f2 = bin(Op::U, mk_and(X(b()), a()), G(mk_or(mk_not(a()), c())));
  CHECK(f1 == f2);
  CHECK(parse("(a & X b) U G(c | !a)") == f1);
  // Ids are unique per structure.
  std::vector<Formula> all{a(), b(), c(), mk_not(a()), F(a()), G(a()), X(a()), f1, mk_true(), mk_false()};
  std::vector<std::uint32_t> ids;
  for (Formula f : all) ids.push_back(f->id);
  std::sort(ids.begin(), ids.end());
  CHECK(std::adjacent_find(ids.begin(), ids.end()) == ids.end());
  CHECK(mk_ap("a")->name == "a");
  CHECK(mk_ap("a")->op == Op::Ap);
}

TEST_CASE("And/Or are flattened / sorted by id and duplicate-free", "[ltl][formula]") {
  Formula abc = mk_and(std::vector<Formula>{a(), b(), c()});
  CHECK(mk_and(mk_and(a(), b()), c()) == abc);
  CHECK(mk_and(a(), mk_and(b(), c())) == abc);
  CHECK(mk_and(std::vector<Formula>{c(), a(), b()}) == abc);
  CHECK(mk_and(std::vector<Formula>{c(), a(), b(), a(), c()}) == abc);
  REQUIRE(abc->op == Op::And);
  REQUIRE(abc->kids.size() == 3);
  for (std::size_t i = 1; i < abc->kids.size(); ++i) CHECK(abc->kids[i - 1]->id < abc->kids[i]->id);

  Formula o = mk_or(std::vector<Formula>{b(), mk_or(c(), a()), b()});
  REQUIRE(o->op == Op::Or);
  CHECK(o->kids.size() == 3);
  CHECK(o == mk_or(mk_or(a(), b()), c()));
  for (std::size_t i = 1; i < o->kids.size(); ++i) CHECK(o->kids[i - 1]->id < o->kids[i]->id);

  // An Or inside an And is not flattened into it.
  Formula mixed = mk_and(a(), mk_or(b(), c()));
  REQUIRE(mixed->op == Op::And);
  CHECK(mixed->kids.size() == 2);
  // Duplicates collapse to the single child.
  CHECK(mk_and(a(), a()) == a());
  CHECK(mk_or(F(a()), F(a())) == F(a()));
  // Commutativity of <-> and xor: one representative.
  CHECK(bin(Op::Equiv, a(), b()) == bin(Op::Equiv, b(), a()));
  CHECK(bin(Op::Xor, a(), b()) == bin(Op::Xor, b(), a()));
}

TEST_CASE("constant and idempotence identities of the factory", "[ltl][formula]") {
  const Formula T = mk_true(), Fa = mk_false();
  // And / Or neutral and absorbing elements, empty and singleton.
  CHECK(mk_and(a(), T) == a());
  CHECK(mk_and(a(), Fa) == Fa);
  CHECK(mk_or(a(), Fa) == a());
  CHECK(mk_or(a(), T) == T);
  CHECK(mk_and(std::vector<Formula>{}) == T);
  CHECK(mk_or(std::vector<Formula>{}) == Fa);
  CHECK(mk_and(std::vector<Formula>{b()}) == b());
  // Complementary literals.
  CHECK(mk_and(a(), mk_not(a())) == Fa);
  CHECK(mk_or(mk_not(b()), b()) == T);
  CHECK(mk_and(std::vector<Formula>{a(), b(), mk_not(b())}) == Fa);
  // Negation.
  CHECK(mk_not(T) == Fa);
  CHECK(mk_not(Fa) == T);
  CHECK(mk_not(mk_not(a())) == a());
  CHECK(mk_unary(Op::Not, a()) == mk_not(a()));
  // Unary temporal operators.
  CHECK(X(T) == T);
  CHECK(X(Fa) == Fa);
  CHECK(F(T) == T);
  CHECK(F(Fa) == Fa);
  CHECK(G(T) == T);
  CHECK(G(Fa) == Fa);
  CHECK(F(F(a())) == F(a()));
  CHECK(G(G(a())) == G(a()));
  CHECK(X(X(a())) != X(a()));
  CHECK(G(F(G(F(a())))) != G(F(a())));  // only direct repetition collapses here
  // Binary temporal operators.
  CHECK(bin(Op::U, a(), T) == T);
  CHECK(bin(Op::U, a(), Fa) == Fa);
  CHECK(bin(Op::U, Fa, b()) == b());
  CHECK(bin(Op::U, a(), a()) == a());
  CHECK(bin(Op::U, T, b()) == F(b()));
  CHECK(bin(Op::R, a(), T) == T);
  CHECK(bin(Op::R, a(), Fa) == Fa);
  CHECK(bin(Op::R, T, b()) == b());
  CHECK(bin(Op::R, b(), b()) == b());
  CHECK(bin(Op::R, Fa, b()) == G(b()));
  CHECK(bin(Op::W, a(), T) == T);
  CHECK(bin(Op::W, Fa, b()) == b());
  CHECK(bin(Op::W, a(), a()) == a());
  CHECK(bin(Op::W, T, b()) == T);
  CHECK(bin(Op::W, a(), Fa) == G(a()));
  CHECK(bin(Op::M, a(), Fa) == Fa);
  CHECK(bin(Op::M, T, b()) == b());
  CHECK(bin(Op::M, a(), a()) == a());
  CHECK(bin(Op::M, Fa, b()) == Fa);
  CHECK(bin(Op::M, a(), T) == F(a()));
  // Boolean connectives.
  CHECK(bin(Op::Implies, T, b()) == b());
  CHECK(bin(Op::Implies, Fa, b()) == T);
  CHECK(bin(Op::Implies, a(), T) == T);
  CHECK(bin(Op::Implies, a(), Fa) == mk_not(a()));
  CHECK(bin(Op::Implies, a(), a()) == T);
  CHECK(bin(Op::Equiv, a(), a()) == T);
  CHECK(bin(Op::Equiv, T, b()) == b());
  CHECK(bin(Op::Equiv, Fa, b()) == mk_not(b()));
  CHECK(bin(Op::Xor, a(), a()) == Fa);
  CHECK(bin(Op::Xor, Fa, b()) == b());
  CHECK(bin(Op::Xor, T, b()) == mk_not(b()));
  CHECK(bin(Op::And, a(), b()) == mk_and(a(), b()));
  CHECK(bin(Op::Or, a(), b()) == mk_or(a(), b()));
  // Misuse of the factories is an error, not a crash.
  CHECK_THROWS_AS(mk_unary(Op::U, a()), std::invalid_argument);
  CHECK_THROWS_AS(mk_binary(Op::G, a(), b()), std::invalid_argument);
}

TEST_CASE("syntactic classes: eventual / universal / boolean / nnf / size", "[ltl][formula]") {
  struct Row {
    const char* text;
    bool eventual, universal;
  };
  // Eventual: f = F f; universal: f = G f. The classes are sound, not complete.
  const Row rows[] = {
      {"a", false, false},          {"!a", false, false},          {"true", true, true},
      {"false", true, true},        {"F a", true, false},          {"G a", false, true},
      {"GF a", true, true},         {"FG a", true, true},          {"X F a", true, false},
      {"X G a", false, true},       {"X a", false, false},         {"a U F b", true, false},
      {"a U b", false, false},      {"G a U G b", false, true},    {"a M F b", true, false},
      {"a M b", false, false},      {"a R G b", false, true},      {"F a R F b", true, false},
      {"a R b", false, false},      {"G a W G b", false, true},    {"a W G b", false, false},
      {"F a W F b", true, false},   {"F a & GF b", true, false},   {"F a | G b", false, false},
      {"G a & G b", false, true},   {"G a | FG b", false, true},   {"F a -> F b", false, false},
      {"G(a | F b)", false, true},  {"F(a & G b)", true, false},   {"GF a & FG b", true, true},
  };
  for (const Row& r : rows) {
    INFO(r.text);
    Formula f = parse(r.text);
    CHECK(f->eventual == r.eventual);
    CHECK(f->universal == r.universal);
    CHECK(is_suspendable(f) == (r.eventual && r.universal));
  }
  // Safety / guarantee / obligation (Černá & Pelánek; the expectations are Spot 2.13's
  // is_syntactic_safety / _guarantee / _obligation on the same formulas).
  struct Hier {
    const char* text;
    bool safety, guarantee, obligation;
  };
  const Hier hier[] = {
      {"a & !b", true, true, true},        {"G a", true, false, true},          {"F a", false, true, true},
      {"X(G a & F b)", false, false, true}, {"G a U b", false, false, true},     {"b U G a", false, false, false},
      {"G a R b", true, false, true},      {"F a R b", false, false, true},     {"F a M b", false, true, true},
      {"G a M b", false, false, false},    {"b M G a", false, false, true},     {"G a W b", true, false, true},
      {"F a W G b", false, false, false},  {"G a W F b", false, false, true},   {"b W F a", false, false, true},
      {"FG a", false, false, false},       {"GF a", false, false, false},       {"F(a & X G b)", false, false, false},
      {"G(a | X F b)", false, false, false}, {"(G a | F b) U F c", false, false, true},
      {"!(G a)", false, true, true},       {"F a -> G b", true, false, true},   {"G a <-> F b", false, false, true},
  };
  for (const Hier& h : hier) {
    INFO(h.text);
    Formula f = parse(h.text);
    CHECK(f->safety == h.safety);
    CHECK(f->guarantee == h.guarantee);
    CHECK(f->obligation == h.obligation);
  }
  CHECK(parse("a & !b | c")->boolean);
  CHECK(parse("a -> (b <-> c xor a)")->boolean);
  CHECK_FALSE(parse("a & X b")->boolean);
  CHECK_FALSE(parse("F a")->boolean);
  CHECK(parse("a & !b | F(c U !a)")->nnf);
  CHECK_FALSE(parse("!(a & b)")->nnf);
  CHECK_FALSE(parse("!F a")->nnf);
  CHECK_FALSE(parse("a -> b")->nnf);
  CHECK_FALSE(parse("a <-> b")->nnf);
  CHECK_FALSE(parse("G(a xor b)")->nnf);
  CHECK(is_literal(a()));
  CHECK(is_literal(mk_not(a())));
  CHECK_FALSE(is_literal(X(a())));
  CHECK_FALSE(is_literal(mk_true()));
  CHECK(a()->size == 1);
  CHECK(parse("a & b")->size == 3);
  CHECK(parse("G(a -> F b)")->size == 5);
  CHECK(parse("a U (b & !c)")->size == 6);
}

TEST_CASE("atomic_propositions: sorted and duplicate-free", "[ltl][formula]") {
  CHECK(atomic_propositions(parse("G(z -> F a) & (m U a) & \"q r\"")) ==
        std::vector<std::string>{"a", "m", "q r", "z"});
  CHECK(atomic_propositions(mk_true()).empty());
  CHECK(atomic_propositions(parse("a & !a | X a")) == std::vector<std::string>{"a"});
}

TEST_CASE("the intern table is safe from several threads", "[ltl][formula]") {
  // Every thread builds the same fresh formulas; all must end up with the same pointers.
  constexpr int kThreads = 4, kPerThread = 300;
  std::vector<std::vector<Formula>> built(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([t, &built] {
      for (int i = 0; i < kPerThread; ++i) {
        Formula p = mk_ap("thread_ap_" + std::to_string(i));
        Formula q = mk_ap("thread_ap_" + std::to_string((i * 7) % kPerThread));
        built[static_cast<std::size_t>(t)].push_back(mk_binary(Op::U, mk_and(p, mk_unary(Op::X, q)), mk_unary(Op::G, p)));
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 1; t < kThreads; ++t) CHECK(built[static_cast<std::size_t>(t)] == built[0]);
}
