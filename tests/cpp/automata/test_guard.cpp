// Guards (automata/guard.hpp): DNF cubes over an AP bitset. Every operation is checked
// against brute-force truth tables over all 2^n letters for random guards with n <= 6
// APs (enumeration is fine in tests; the library itself never enumerates letters).
#include "mvltl/automata/guard.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <vector>

using mvltl::automata::Cube;
using mvltl::automata::Guard;
using mvltl::automata::kMaxAps;
using mvltl::automata::Letter;

namespace {

constexpr int kAps = 6;
constexpr Letter kLetters = Letter{1} << kAps;

// A random guard over the first `n` APs: up to 4 cubes, each AP absent / positive / negative.
// Some cubes are inconsistent on purpose (from_cube drops them).
Guard random_guard(std::mt19937& rng, int n = kAps) {
  Guard g;
  const int cubes = static_cast<int>(rng() % 5);
  for (int k = 0; k < cubes; ++k) {
    Cube c;
    for (int i = 0; i < n; ++i) {
      const unsigned r = rng() % 6;
      if (r == 0) c.pos |= Letter{1} << i;
      else if (r == 1) c.neg |= Letter{1} << i;
    }
    if (rng() % 10 == 0) c.pos |= c.neg;  // inconsistent unless neg was empty
    g = g | Guard::from_cube(c);
  }
  return g;
}

std::vector<bool> table(const Guard& g) {
  std::vector<bool> t(kLetters);
  for (Letter s = 0; s < kLetters; ++s) t[s] = g.contains(s);
  return t;
}

int brute_distance(const Guard& g, Letter s) {
  int best = kMaxAps + 1;
  for (Letter t = 0; t < kLetters; ++t)
    if (g.contains(t)) best = std::min(best, __builtin_popcountll(s ^ t));
  return best;
}

bool brute_implies(const Guard& a, const Guard& b) {
  for (Letter s = 0; s < kLetters; ++s)
    if (a.contains(s) && !b.contains(s)) return false;
  return true;
}

// The guard's cubes satisfy the invariant of normalize().
bool normalized(const Guard& g) {
  const auto& v = g.cubes();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].consistent()) return false;
    if (i > 0 && !(v[i - 1] < v[i])) return false;
    for (std::size_t j = 0; j < v.size(); ++j)
      if (i != j && v[i].subset_of(v[j])) return false;
  }
  return true;
}

// The same function, written as the disjunction of its minterms.
Guard minterm_form(const Guard& g) {
  Guard out;
  const Letter all = kLetters - 1;
  for (Letter s = 0; s < kLetters; ++s)
    if (g.contains(s)) out = out | Guard::from_cube(Cube{s, all & ~s});
  return out;
}

std::string show(const Guard& g) { return g.to_hoa(); }

}  // namespace

TEST_CASE("guard: constants / literals / cubes", "[automata][guard]") {
  CHECK(Guard::truth().is_true());
  CHECK_FALSE(Guard::truth().is_false());
  CHECK(Guard::falsity().is_false());
  CHECK(Guard().is_false());
  CHECK(Guard::truth().contains(0));
  CHECK(Guard::truth().contains(~Letter{0}));
  CHECK_FALSE(Guard::falsity().contains(0));
  CHECK(Guard::truth().distance(0b1011) == 0);
  CHECK(Guard::falsity().distance(0) == kMaxAps + 1);
  const Guard a = Guard::literal(0, true), nb = Guard::literal(1, false);
  CHECK(a.contains(0b01));
  CHECK_FALSE(a.contains(0b10));
  CHECK(nb.contains(0b01));
  CHECK_FALSE(nb.contains(0b10));
  CHECK(Guard::literal(63, true).contains(Letter{1} << 63));
  CHECK_THROWS_AS(Guard::literal(64, true), std::invalid_argument);
  CHECK_THROWS_AS(Guard::literal(-1, false), std::invalid_argument);
  CHECK(Guard::from_cube(Cube{0b1, 0b1}).is_false());  // inconsistent cube
  CHECK(Guard::from_cube(Cube{}).is_true());
  const Cube c{0b0101, 0b0010};
  CHECK(c.contains(0b0101));
  CHECK(c.contains(0b1101));
  CHECK_FALSE(c.contains(0b0111));
  CHECK(c.distance(0b0010) == 3);
  CHECK(Cube{0b0111, 0}.subset_of(Cube{0b0001, 0}));
  CHECK_FALSE(Cube{0b0001, 0}.subset_of(Cube{0b0111, 0}));
  CHECK((a & nb).support() == 0b11);
  CHECK(Guard::truth().support() == 0);
  CHECK((a & nb).intersects(a));
  CHECK_FALSE(a.intersects(!a));
  // c&x | c&!x = c
  const Guard b = Guard::literal(1, true), cc = Guard::literal(2, true);
  CHECK(((a & b) | (a & !b)) == a);
  CHECK((((a & b & cc) | (a & !b & cc)) | (a & !cc)) == a);
  CHECK((a | !a).is_true());
  CHECK((a & !a).is_false());
}

TEST_CASE("guard: D_V equals the brute-force Hamming distance", "[automata][guard]") {
  std::mt19937 rng(1);
  for (int i = 0; i < 1500; ++i) {
    const Guard g = random_guard(rng);
    INFO("case " << i << ": [" << show(g) << "]");
    for (Letter s = 0; s < kLetters; ++s) {
      const int d = g.distance(s);
      if (d != brute_distance(g, s)) FAIL("letter " << s << ": distance " << d << ", brute force " << brute_distance(g, s));
      if ((d == 0) != g.contains(s)) FAIL("letter " << s << ": distance 0 iff the guard holds");
    }
    // APs the guard does not mention do not count.
    CHECK(g.distance(Letter{1} << 40 | 0b10101) == g.distance(0b10101));
  }
  // The paper's example shape: g2 & !o on the empty label costs 1, on {o} costs 2.
  const Guard g2_no = Guard::literal(1, true) & Guard::literal(0, false);
  CHECK(g2_no.distance(0b00) == 1);
  CHECK(g2_no.distance(0b01) == 2);
  CHECK(g2_no.distance(0b10) == 0);
}

TEST_CASE("guard: & | ! agree with truth tables and keep the invariant", "[automata][guard]") {
  std::mt19937 rng(2);
  for (int i = 0; i < 2000; ++i) {
    const Guard x = random_guard(rng), y = random_guard(rng);
    INFO("case " << i << ": x = [" << show(x) << "], y = [" << show(y) << "]");
    const auto tx = table(x), ty = table(y);
    const Guard conj = x & y, disj = x | y, neg = !x;
    const auto tc = table(conj), td = table(disj), tn = table(neg);
    for (Letter s = 0; s < kLetters; ++s) {
      if (tc[s] != (tx[s] && ty[s])) FAIL("& wrong on letter " << s);
      if (td[s] != (tx[s] || ty[s])) FAIL("| wrong on letter " << s);
      if (tn[s] == tx[s]) FAIL("! wrong on letter " << s);
    }
    CHECK(normalized(x));
    CHECK(normalized(conj));
    CHECK(normalized(disj));
    CHECK(normalized(neg));
    CHECK(conj.is_false() == std::none_of(tc.begin(), tc.end(), [](bool b) { return b; }));
    CHECK(x.intersects(y) == !conj.is_false());
    CHECK((conj.support() & ~(x.support() | y.support())) == 0);
  }
}

TEST_CASE("guard: implies and equivalent agree with brute force", "[automata][guard]") {
  std::mt19937 rng(3);
  int implied = 0;
  for (int i = 0; i < 3000; ++i) {
    const Guard x = random_guard(rng);
    // Mix in related pairs so that implications and equivalences are frequent.
    Guard y;
    switch (i % 4) {
      case 0: y = random_guard(rng); break;
      case 1: y = x | random_guard(rng); break;
      case 2: y = x & random_guard(rng); break;
      default: y = minterm_form(x); break;
    }
    INFO("case " << i << ": x = [" << show(x) << "], y = [" << show(y) << "]");
    CHECK(x.implies(y) == brute_implies(x, y));
    CHECK(y.implies(x) == brute_implies(y, x));
    CHECK(x.equivalent(y) == (brute_implies(x, y) && brute_implies(y, x)));
    implied += x.implies(y);
  }
  CHECK(implied > 1000);
  CHECK(Guard::falsity().implies(Guard::falsity()));
  CHECK(Guard::falsity().implies(Guard::literal(3, true)));
  CHECK(Guard::literal(3, true).implies(Guard::truth()));
  CHECK_FALSE(Guard::truth().implies(Guard::literal(3, true)));
}

TEST_CASE("guard: canonical form is equal for equivalent guards", "[automata][guard]") {
  std::mt19937 rng(4);
  for (int i = 0; i < 1500; ++i) {
    const Guard x = random_guard(rng);
    const Guard cx = x.canonical();
    INFO("case " << i << ": x = [" << show(x) << "], canonical [" << show(cx) << "]");
    CHECK(table(cx) == table(x));
    CHECK(normalized(cx));
    // Every cube of the canonical form is a prime implicant.
    for (const Cube& c : cx.cubes()) {
      CHECK(Guard::from_cube(c).implies(x));
      for (int v = 0; v < kAps; ++v) {
        const Letter bit = Letter{1} << v;
        if (!((c.pos | c.neg) & bit)) continue;
        CHECK_FALSE(Guard::from_cube(Cube{c.pos & ~bit, c.neg & ~bit}).implies(x));
      }
    }
    // Equivalent guards written differently.
    CHECK(minterm_form(x).canonical() == cx);
    CHECK((!!x).canonical() == cx);
    CHECK((x | (x & random_guard(rng))).canonical() == cx);
    CHECK(cx.canonical() == cx);
  }
  // The classic case normalize() cannot finish: a!b | b!c | c!a == !a b | !b c | !c a.
  const Guard a = Guard::literal(0, true), b = Guard::literal(1, true), c = Guard::literal(2, true);
  const Guard left = (a & !b) | (b & !c) | (c & !a);
  const Guard right = (!a & b) | (!b & c) | (!c & a);
  CHECK(left.equivalent(right));
  CHECK(left.canonical() == right.canonical());
  CHECK(left.canonical().cubes().size() == 6);
}

TEST_CASE("guard: to_string and to_hoa", "[automata][guard]") {
  const std::vector<std::string> aps = {"a", "b", "Goal", "x y"};
  const Guard a = Guard::literal(0, true), b = Guard::literal(1, true), goal = Guard::literal(2, true);
  CHECK(Guard::truth().to_string(aps) == "true");
  CHECK(Guard::falsity().to_string(aps) == "false");
  CHECK(Guard::truth().to_hoa() == "t");
  CHECK(Guard::falsity().to_hoa() == "f");
  CHECK(a.to_string(aps) == "a");
  CHECK((!a).to_string(aps) == "!a");
  CHECK((a & !b).to_string(aps) == "a & !b");
  CHECK((a & !b).to_hoa() == "0&!1");
  const Guard g = (a & !b) | goal;
  CHECK(g.to_hoa() == "0&!1 | 2");  // cubes sorted by (pos, neg) masks
  CHECK(g.to_string(aps) == "a & !b | \"Goal\"");
  CHECK(Guard::literal(3, false).to_string(aps) == "!\"x y\"");
  CHECK(Guard::literal(5, true).to_string(aps) == "p5");  // no name given
  CHECK(Guard::literal(12, false).to_hoa() == "!12");
}
