// Parser and printer (ltl/parser.hpp, ltl/printer.hpp): every operator in Spot and
// LTL2BA/SPIN syntax, precedence and associativity, quoted APs, glued operators, error
// columns and messages, the nesting limit, a fuzz of random bytes and token soups, and the
// print -> parse round trip on seeded random formulas.
#include "../support/ltl_oracle.hpp"
#include "mvltl/ltl/parser.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <vector>

#include "mvltl/ltl/formula.hpp"
#include "mvltl/ltl/printer.hpp"

using namespace mvltl::ltl;

namespace {

Formula ap(const std::string& n) { return mk_ap(n); }
Formula F(Formula f) { return mk_unary(Op::F, f); }
Formula G(Formula f) { return mk_unary(Op::G, f); }
Formula X(Formula f) { return mk_unary(Op::X, f); }
Formula bin(Op op, Formula l, Formula r) { return mk_binary(op, l, r); }
Formula a = ap("a"), b = ap("b"), c = ap("c");

// A random formula of about `size` nodes built with the factory functions, over `aps`.
Formula random_formula(std::mt19937& rng, int size, const std::vector<std::string>& aps) {
  return mvltl::testing::random_formula(rng, size, aps, static_cast<int>(aps.size()) + 2);
}

// Expects parse(text) to throw a ParseError at `column` whose message contains `piece`.
void expect_error(const std::string& text, std::size_t column, const std::string& piece) {
  INFO("input: " << text);
  try {
    Formula f = parse(text);
    FAIL("parsed as " << to_string(f));
  } catch (const ParseError& e) {
    CHECK(e.column() == column);
    CHECK_THAT(e.message(), Catch::Contains(piece));
    CHECK_THAT(std::string(e.what()), Catch::StartsWith("column " + std::to_string(column) + ": "));
  }
}

}  // namespace

TEST_CASE("parser: every operator / Spot syntax", "[ltl][parser]") {
  CHECK(parse("a") == a);
  CHECK(parse("true") == mk_true());
  CHECK(parse("1") == mk_true());
  CHECK(parse("false") == mk_false());
  CHECK(parse("0") == mk_false());
  CHECK(parse("!a") == mk_not(a));
  CHECK(parse("X a") == X(a));
  CHECK(parse("F a") == F(a));
  CHECK(parse("G a") == G(a));
  CHECK(parse("a U b") == bin(Op::U, a, b));
  CHECK(parse("a R b") == bin(Op::R, a, b));
  CHECK(parse("a W b") == bin(Op::W, a, b));
  CHECK(parse("a M b") == bin(Op::M, a, b));
  CHECK(parse("a & b") == mk_and(a, b));
  CHECK(parse("a && b") == mk_and(a, b));
  CHECK(parse("a * b") == mk_and(a, b));
  CHECK(parse("a | b") == mk_or(a, b));
  CHECK(parse("a || b") == mk_or(a, b));
  CHECK(parse("a + b") == mk_or(a, b));
  CHECK(parse("a -> b") == bin(Op::Implies, a, b));
  CHECK(parse("a => b") == bin(Op::Implies, a, b));
  CHECK(parse("a <-> b") == bin(Op::Equiv, a, b));
  CHECK(parse("a <=> b") == bin(Op::Equiv, a, b));
  CHECK(parse("a xor b") == bin(Op::Xor, a, b));
  CHECK(parse("a ^ b") == bin(Op::Xor, a, b));
  CHECK(parse("~a") == mk_not(a));
}

TEST_CASE("parser: LTL2BA / SPIN syntax", "[ltl][parser]") {
  CHECK(parse("[] a") == G(a));
  CHECK(parse("<> a") == F(a));
  CHECK(parse("[]<>a") == G(F(a)));
  CHECK(parse("<>[]a") == F(G(a)));
  CHECK(parse("a V b") == bin(Op::R, a, b));
  CHECK(parse("a /\\ b") == mk_and(a, b));
  CHECK(parse("a \\/ b") == mk_or(a, b));
  CHECK(parse("[](a -> <>b) && !c") == parse("G(a -> F b) & !c"));
  CHECK(parse("[] (a || b) -> X c") == parse("G(a | b) -> X c"));
  // The SPIN printer re-parses to the same formula when there is no W / M to expand.
  for (const char* text : {"G(a -> F b) & !c", "a R (b U c)", "X !a | GF b", "a <-> b xor c"}) {
    INFO(text);
    Formula f = parse(text);
    CHECK(parse(to_spin_string(f)) == f);
  }
  // W and M are expanded: a W b = b V (a || b), a M b = b U (a && b).
  CHECK(parse(to_spin_string(parse("a W b"))) == bin(Op::R, b, mk_or(a, b)));
  CHECK(parse(to_spin_string(parse("a M b"))) == bin(Op::U, b, mk_and(a, b)));
  CHECK(to_spin_string(parse("G F a & b")).find("[]") != std::string::npos);
  CHECK(to_spin_string(parse("F a | b")).find("<>") != std::string::npos);
  CHECK(to_spin_string(parse("a & b")).find("&&") != std::string::npos);
  CHECK(to_spin_string(parse("a | b")).find("||") != std::string::npos);
}

TEST_CASE("parser: precedence and associativity", "[ltl][parser]") {
  // Low to high: -> <-> (right), | (left), xor (left), & (left), U R W M V (right), unary.
  CHECK(parse("a | b & c") == mk_or(a, mk_and(b, c)));
  CHECK(parse("a & b | c") == mk_or(mk_and(a, b), c));
  CHECK(parse("a & b U c") == mk_and(a, bin(Op::U, b, c)));
  CHECK(parse("a U b & c") == mk_and(bin(Op::U, a, b), c));
  CHECK(parse("!a U b") == bin(Op::U, mk_not(a), b));
  CHECK(parse("F a U b") == bin(Op::U, F(a), b));
  CHECK(parse("X a & b") == mk_and(X(a), b));
  CHECK(parse("a -> b | c") == bin(Op::Implies, a, mk_or(b, c)));
  CHECK(parse("a | b -> c") == bin(Op::Implies, mk_or(a, b), c));
  CHECK(parse("a -> b -> c") == bin(Op::Implies, a, bin(Op::Implies, b, c)));
  CHECK(parse("a <-> b -> c") == bin(Op::Equiv, a, bin(Op::Implies, b, c)));
  CHECK(parse("a -> b <-> c") == bin(Op::Implies, a, bin(Op::Equiv, b, c)));
  CHECK(parse("a U b U c") == bin(Op::U, a, bin(Op::U, b, c)));
  CHECK(parse("a R b U c") == bin(Op::R, a, bin(Op::U, b, c)));
  CHECK(parse("a W b M c") == bin(Op::W, a, bin(Op::M, b, c)));
  CHECK(parse("a V b V c") == bin(Op::R, a, bin(Op::R, b, c)));
  CHECK(parse("a xor b xor c") == bin(Op::Xor, bin(Op::Xor, a, b), c));
  CHECK(parse("a | b xor c") == mk_or(a, bin(Op::Xor, b, c)));
  CHECK(parse("a & b xor c") == bin(Op::Xor, mk_and(a, b), c));
  CHECK(parse("a xor b -> c") == bin(Op::Implies, bin(Op::Xor, a, b), c));
  CHECK(parse("a xor b | c") == mk_or(bin(Op::Xor, a, b), c));
  CHECK(parse("a xor b & c") == bin(Op::Xor, a, mk_and(b, c)));
  CHECK(parse("(a U b) U c") == bin(Op::U, bin(Op::U, a, b), c));
  CHECK(parse("(a -> b) -> c") == bin(Op::Implies, bin(Op::Implies, a, b), c));
  CHECK(parse("!a & b") == mk_and(mk_not(a), b));
  CHECK(parse("!(a & b)") == mk_not(mk_and(a, b)));
  CHECK(parse("G a -> F b") == bin(Op::Implies, G(a), F(b)));
  CHECK(parse("X X a U !b") == bin(Op::U, X(X(a)), mk_not(b)));
  CHECK(parse("  ( ( a ) )  ") == a);
  CHECK(parse("a\t&\nb\r") == mk_and(a, b));
}

TEST_CASE("parser: quoted and unusual atomic propositions", "[ltl][parser]") {
  CHECK(parse("\"a b\" & c") == mk_and(ap("a b"), c));
  CHECK(parse("\"Goal\"") == ap("Goal"));
  CHECK(parse("\"true\"") == ap("true"));
  CHECK(parse("\"true\"") != mk_true());
  CHECK(parse("\"G\" U \"F\"") == bin(Op::U, ap("G"), ap("F")));
  CHECK(parse("\"a\"") == a);
  CHECK(parse("G\"x-1\"") == G(ap("x-1")));
  CHECK(parse("_x1 & g12_B") == mk_and(ap("_x1"), ap("g12_B")));
  // Identifiers run on: `aUb` is one AP, as in Spot (the operators are uppercase).
  CHECK(parse("aUb") == ap("aUb"));
  CHECK(parse("trueish") == ap("trueish"));
  // quote_ap / to_string quote exactly what needs quoting.
  CHECK(quote_ap("a") == "a");
  CHECK(quote_ap("_a9") == "_a9");
  CHECK(quote_ap("Goal") == "\"Goal\"");
  CHECK(quote_ap("a b") == "\"a b\"");
  CHECK(quote_ap("true") == "\"true\"");
  CHECK(quote_ap("xor") == "\"xor\"");
  CHECK(quote_ap("9a") == "\"9a\"");
  for (const char* name : {"Goal", "a b", "true", "false", "xor", "G", "x-1", "9"}) {
    INFO(name);
    Formula f = mk_and(ap(name), F(ap(name)));
    CHECK(parse(to_string(f)) == f);
  }
}

TEST_CASE("parser: glued operators", "[ltl][parser]") {
  CHECK(parse("GFa") == G(F(a)));
  CHECK(parse("FGa") == F(G(a)));
  CHECK(parse("XXa") == X(X(a)));
  CHECK(parse("!GFa") == mk_not(G(F(a))));
  CHECK(parse("GF!a") == G(F(mk_not(a))));
  CHECK(parse("GFa&FGb") == mk_and(G(F(a)), F(G(b))));
  CHECK(parse("G!o&F(g1&F g2)") == parse("G !o & F (g1 & F g2)"));
  CHECK(parse("a&&b||c") == mk_or(mk_and(a, b), c));
  CHECK(parse("a->b") == bin(Op::Implies, a, b));
  CHECK(parse("(a)U(b)") == bin(Op::U, a, b));
  CHECK(parse("[]<>a->[]<>b") == bin(Op::Implies, G(F(a)), G(F(b))));
  CHECK(parse("XF\"G\"") == X(F(ap("G"))));
}

TEST_CASE("parser: errors give the column and what was expected", "[ltl][parser]") {
  expect_error("", 1, "expected a formula");
  expect_error("", 1, "end of the formula");
  expect_error("a &", 4, "expected a formula");
  expect_error("a U", 4, "end of the formula");
  expect_error("& a", 1, "found an operator");
  expect_error("(a | b", 7, "expected ')' to close the '(' at column 1");
  expect_error("F((a) U b", 10, "'(' at column 2");
  expect_error("a b", 3, "unexpected an atomic proposition");
  expect_error("a b", 3, "expected a binary operator or the end of the formula");
  expect_error("a )", 3, "unexpected ')'");
  expect_error("a $ b", 3, "unexpected character '$'");
  expect_error("G A", 3, "unexpected character 'A'");
  expect_error("G A", 3, "[a-z_][A-Za-z0-9_]*");
  expect_error("a & \"b", 5, "unterminated quoted atomic proposition");
  expect_error("\"\" & a", 1, "empty quoted atomic proposition");
  expect_error("a & ()", 6, "found ')'");
  expect_error("a <- b", 3, "unexpected character '<'");
  expect_error("a - b", 3, "unexpected character '-'");
  expect_error(std::string("a & \x01"), 5, "byte 1");
  expect_error(std::string("a \xff"), 3, "byte 255");
  expect_error("a U U b", 5, "found an operator");
  expect_error("!", 2, "expected a formula");
  expect_error("a & b)", 6, "unexpected ')'");
  expect_error("true false", 6, "unexpected a constant");
  // ParseError is a std::invalid_argument, so callers may catch either.
  CHECK_THROWS_AS(parse("a &"), std::invalid_argument);
}

TEST_CASE("parser: deep nesting is an error / not a crash", "[ltl][parser]") {
  const int n = 100000;
  for (const std::string& text : {std::string(n, '(') + "a" + std::string(n, ')'), std::string(n, '!') + "a",
                                  std::string(n, 'X') + " a", std::string(n, 'G') + "a"}) {
    INFO("input starts with " << text.substr(0, 5) << " (" << text.size() << " bytes)");
    try {
      (void)parse(text);
      FAIL("a formula nested " << n << " deep was accepted");
    } catch (const ParseError& e) {
      CHECK_THAT(e.message(), Catch::Contains("nested too deeply"));
      CHECK(e.column() >= 1);
      CHECK(e.column() <= text.size() + 1);
    }
  }
  std::string chain = "a";
  for (int i = 0; i < n; ++i) chain += " U a";
  CHECK_THROWS_AS(parse(chain), ParseError);
  // Moderate nesting parses.
  CHECK(parse(std::string(200, '(') + "a" + std::string(200, ')')) == a);
  Formula x = a;
  for (int i = 0; i < 200; ++i) x = X(x);
  CHECK(parse(std::string(200, 'X') + "a") == x);
  // A long flat conjunction has no nesting at all.
  std::string flat = "p0";
  for (int i = 1; i < 20000; ++i) flat += " & p" + std::to_string(i % 50);
  Formula conj = parse(flat);
  REQUIRE(conj->op == Op::And);
  CHECK(conj->kids.size() == 50);
}

TEST_CASE("parser: the nesting limit", "[ltl][parser]") {
  // The limit counts parser recursion levels (2000), not nesting levels: one parenthesis
  // level costs three (implication, temporal, unary), so 666 parentheses is the deepest
  // accepted, while 1999 unary operators in a row are fine.
  CHECK_NOTHROW(parse(std::string(600, '(') + "a" + std::string(600, ')')));
  CHECK_THROWS_AS(parse(std::string(700, '(') + "a" + std::string(700, ')')), ParseError);
  CHECK_NOTHROW(parse(std::string(1990, '!') + "a"));
  CHECK_THROWS_AS(parse(std::string(2001, '!') + "a"), ParseError);
}

TEST_CASE("parser fuzz: random bytes and token soups parse or throw ParseError", "[ltl][parser][fuzz]") {
  const unsigned seed = 20240611u;
  std::mt19937 rng(seed);
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  static const std::vector<std::string> tokens = {
      "a", "b", "c1", "\"q r\"", "\"", "true", "false", "1", "0", "!", "~", "X", "F", "G", "[]", "<>", "U", "R", "W",
      "M", "V", "&", "&&", "*", "/\\", "|", "||", "+", "\\/", "->", "=>", "<->", "<=>", "xor", "^", "(", ")", " ",
      "GF", "FG", "<", "-", ">", "=", "/", "\\", "A", "$", "\t"};
  int parsed = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string text;
    if (i % 2 == 0) {
      const int len = pick(24);
      for (int k = 0; k < len; ++k) text += static_cast<char>(pick(256));
    } else {
      const int len = 1 + pick(16);
      for (int k = 0; k < len; ++k) text += tokens[static_cast<std::size_t>(pick(static_cast<int>(tokens.size())))];
    }
    try {
      Formula f = parse(text);
      ++parsed;
      // Whatever parses prints back to the same formula.
      if (parse(to_string(f)) != f) FAIL("seed " << seed << " case " << i << ": round trip of '" << text << "'");
    } catch (const ParseError& e) {
      if (e.column() < 1 || e.column() > text.size() + 1)
        FAIL("seed " << seed << " case " << i << ": column " << e.column() << " outside the input '" << text << "'");
    } catch (const std::exception& e) {
      FAIL("seed " << seed << " case " << i << ": '" << text << "' threw a non-ParseError: " << e.what());
    }
  }
  CHECK(parsed > 100);  // the soups do hit valid formulas
}

TEST_CASE("printer: print -> parse round trip on random formulas", "[ltl][parser][printer]") {
  const unsigned seed = 7u;
  std::mt19937 rng(seed);
  const std::vector<std::string> aps = {"a", "b", "c", "goal_1", "Goal", "x y", "true", "G"};
  for (int i = 0; i < 5000; ++i) {
    const int size = 1 + static_cast<int>(rng() % 25);
    Formula f = random_formula(rng, size, aps);
    const std::string text = to_string(f);
    Formula g = nullptr;
    try {
      g = parse(text);
    } catch (const ParseError& e) {
      FAIL("seed " << seed << " case " << i << ": '" << text << "' does not parse: " << e.what());
    }
    if (g != f) FAIL("seed " << seed << " case " << i << ": '" << text << "' parses to '" << to_string(g) << "'");
    // SPIN output re-parses too (to a formula without W / M).
    Formula s = parse(to_spin_string(f));
    std::vector<Formula> todo{s};
    while (!todo.empty()) {
      Formula h = todo.back();
      todo.pop_back();
      if (h->op == Op::W || h->op == Op::M) FAIL("seed " << seed << " case " << i << ": W/M left in SPIN output of " << text);
      for (Formula k : h->kids) todo.push_back(k);
    }
  }
  SUCCEED();
}

TEST_CASE("printer: fewest parentheses", "[ltl][printer]") {
  // Children of & and | print in id order, so only the parentheses are checked here.
  CHECK(to_string(parse("(a & b) | c")).find('(') == std::string::npos);
  CHECK(to_string(parse("a & (b | c)")).find(" | ") > to_string(parse("a & (b | c)")).find('('));
  CHECK(to_string(parse("G F a")) == "GFa");
  CHECK(to_string(parse("G (a -> F b)")) == "G(a -> Fb)");
  CHECK(to_string(parse("(a U b) U c")) == "(a U b) U c");
  CHECK(to_string(parse("a U (b U c)")) == "a U (b U c)");
  CHECK(to_string(parse("!a")) == "!a");
  CHECK(to_string(parse("!(a & b)")) == "!(a & b)");
  CHECK(to_string(mk_true()) == "true");
  CHECK(to_string(mk_false()) == "false");
}
