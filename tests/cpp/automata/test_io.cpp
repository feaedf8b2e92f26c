// Automaton formats (automata/io.hpp): HOA write -> read round trips (acceptance compared
// on random lassos), HOA errors that name the line, a fuzz of >= 10^4 mutated HOA texts
// (parse or throw HoaError / std::invalid_argument, never anything else), and the pieces
// DOT, never-claim and JSON output must contain (JSON checked with nlohmann).
#include "../support/ltl_oracle.hpp"
#include "mvltl/automata/io.hpp"

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "mvltl/automata/analysis.hpp"
#include "mvltl/automata/reduce.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/ltl/formula.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/ltl/printer.hpp"

using namespace mvltl::automata;
using mvltl::ltl::Formula;

namespace {

// The output of Spot's `ltl2tgba -B 'GF a'`, with a comment and a state name added.
const std::string kSpotGFa =
    "HOA: v1\n"
    "name: \"GFa\"\n"
    "States: 2\n"
    "Start: 0\n"
    "AP: 1 \"a\"\n"
    "acc-name: Buchi\n"
    "Acceptance: 1 Inf(0)\n"
    "properties: trans-labels explicit-labels state-acc complete\n"
    "properties: deterministic stutter-invariant\n"
    "--BODY--\n"
    "State: 0 \"waiting\" /* no a yet */\n"
    "[!0] 0\n"
    "[0] 1\n"
    "State: 1 {0}\n"
    "[!0] 0\n"
    "[0] 1\n"
    "--END--\n";

std::vector<Letter> random_word(std::mt19937& rng, std::size_t num_aps, int min_len, int max_len) {
  const Letter mask = (Letter{1} << num_aps) - 1;
  std::vector<Letter> w(static_cast<std::size_t>(min_len + static_cast<int>(rng() % static_cast<unsigned>(max_len - min_len + 1))));
  for (Letter& l : w) l = rng() & mask;
  return w;
}

// Same language on `count` random lassos (both automata over the same AP list).
bool same_acceptance(const Buchi& x, const Buchi& y, std::mt19937& rng, int count) {
  for (int k = 0; k < count; ++k) {
    const auto prefix = random_word(rng, x.aps().size(), 0, 3), cycle = random_word(rng, x.aps().size(), 1, 4);
    if (accepts_lasso(x, prefix, cycle) != accepts_lasso(y, prefix, cycle)) return false;
  }
  return true;
}

Formula random_formula(std::mt19937& rng, int size) {
  static const std::vector<std::string> aps = {"a", "b", "c"};
  return mvltl::testing::random_formula(rng, size, aps, 3, /*constants=*/false);
}

// from_hoa(text) must throw HoaError whose message starts with "HOA line <line>: " and holds `piece`.
void expect_hoa_error(const std::string& text, int line, const std::string& piece) {
  INFO("input:\n" << text);
  try {
    (void)from_hoa(text);
    FAIL("accepted");
  } catch (const HoaError& e) {
    CHECK_THAT(std::string(e.what()), Catch::StartsWith("HOA line " + std::to_string(line) + ": "));
    CHECK_THAT(std::string(e.what()), Catch::Contains(piece));
  }
}

const std::string kHeader =
    "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\n";  // body starts on line 7

std::size_t count(const std::string& s, const std::string& piece) {
  std::size_t n = 0;
  for (std::size_t p = s.find(piece); p != std::string::npos; p = s.find(piece, p + piece.size())) ++n;
  return n;
}

}  // namespace

TEST_CASE("HOA: a Spot automaton is read", "[automata][io]") {
  const Buchi a = from_hoa(kSpotGFa);
  CHECK(a.num_states() == 2);
  CHECK(a.initial() == 0);
  CHECK(a.aps() == std::vector<std::string>{"a"});
  CHECK(a.name() == "GFa");
  CHECK(a.is_state_based());
  CHECK(a.accepting_states() == std::vector<State>{1});
  CHECK(accepts_lasso(a, {}, {0, 1}));
  CHECK_FALSE(accepts_lasso(a, {1, 1}, {0}));
  // Transition-based marks, `Acceptance: 0 t`, labels with parentheses, missing States:.
  const Buchi t = from_hoa(
      "HOA: v1 Start: 0 AP: 3 \"p\" \"q\" \"r\" Acceptance: 1 Inf(0) --BODY--\n"
      "State: 0 [(0 | 1) & !2] 0 {0} [t] 1\nState: 1 [f] 0 [!(0&1)] 1\n--END--");
  CHECK(t.num_states() == 2);
  CHECK_FALSE(t.is_state_based());
  CHECK(accepts_lasso(t, {}, {0b001}));
  CHECK_FALSE(accepts_lasso(t, {}, {0b100}));
  const Buchi all = from_hoa("HOA: v1\nStart: 0\nAP: 0\nAcceptance: 0 t\n--BODY--\nState: 0\n[t] 0\n--END--\n");
  CHECK(accepts_lasso(all, {}, {0}));
}

TEST_CASE("HOA: write -> read round trip preserves the automaton", "[automata][io]") {
  const unsigned seed = 8u;
  std::mt19937 rng(seed);
  TranslateOptions sb;
  sb.state_based = true;
  for (int i = 0; i < 400; ++i) {
    Formula f = random_formula(rng, 2 + static_cast<int>(rng() % 11));
    for (const Buchi& a : {translate(f), translate(f, sb)}) {
      const std::string text = to_hoa(a);
      INFO("seed " << seed << " case " << i << ": " << mvltl::ltl::to_string(f) << "\n" << text);
      Buchi b;
      REQUIRE_NOTHROW(b = from_hoa(text));
      CHECK(b.num_states() == a.num_states());
      CHECK(b.num_edges() == a.num_edges());
      CHECK(b.initial() == a.initial());
      CHECK(b.aps() == a.aps());
      CHECK(b.is_state_based() == a.is_state_based());
      CHECK(count(text, "state-acc") == (a.is_state_based() ? 1u : 0u));
      for (std::size_t e = 0; e < a.num_edges() && e < b.num_edges(); ++e) {
        CHECK(a.edges()[e].guard.equivalent(b.edges()[e].guard));
        CHECK(a.edges()[e].accepting == b.edges()[e].accepting);
      }
      CHECK(same_acceptance(a, b, rng, 10));
      CHECK(to_hoa(b) == text);
    }
  }
}

TEST_CASE("HOA: names and AP names survive the round trip", "[automata][io]") {
  // Names with quotes (from quoted APs) and AP names with a backslash are escaped on writing;
  // reading must undo the escaping.
  const Buchi a = translate("F \"Goal\" & G \"x\\y\"");
  REQUIRE(a.aps() == std::vector<std::string>{"Goal", "x\\y"});
  const Buchi b = from_hoa(to_hoa(a));
  CHECK(b.aps() == a.aps());
  CHECK(b.name() == a.name());
}

TEST_CASE("HOA: malformed input names the line", "[automata][io]") {
  expect_hoa_error("", 1, "expected 'HOA: v1'");
  expect_hoa_error("HOA: v2\n", 1, "only HOA version v1");
  expect_hoa_error("HOA: v1\nStates: 2\nStart: 0\n", 4, "missing --BODY--");
  expect_hoa_error("HOA: v1\nStates: x\n", 2, "expected a number of states, found 'x'");
  // the same AP twice: the guard "l1 & !l1" would read as true
  expect_hoa_error("HOA: v1\nStates: 1\nStart: 0\nAP: 2 \"l1\" \"l1\"\nAcceptance: 1 Inf(0)\n--BODY--\n", 4,
                   "the AP \"l1\" is listed twice");
  expect_hoa_error("HOA: v1\nStates: 99999999999\n", 2, "out of range");
  expect_hoa_error("HOA: v1\nStart: 0\nAcceptance: 2 Inf(0)&Inf(1)\n--BODY--\n--END--\n", 3, "unsupported acceptance");
  expect_hoa_error("HOA: v1\nStart: 0\nAcceptance: 1 Fin(0)\n--BODY--\n--END--\n", 3, "expected Büchi");
  expect_hoa_error("HOA: v1\nStart: 0\n--BODY--\n--END--\n", 3, "missing 'Acceptance:'");
  expect_hoa_error("HOA: v1\nAcceptance: 1 Inf(0)\n--BODY--\n--END--\n", 3, "missing 'Start:'");
  expect_hoa_error("HOA: v1\nStart: 0\nStart: 1\n", 3, "several initial states");
  expect_hoa_error("HOA: v1\nStart: 0 & 1\n", 2, "alternating initial states");
  expect_hoa_error("HOA: v1\nAP: 2 \"a\" b\n", 2, "expected a quoted AP name");
  expect_hoa_error("HOA: v1\nAlias: @x 0\n", 2, "aliases");
  expect_hoa_error(kHeader + "[0] 1\n--END--\n", 7, "edge before the first 'State:'");
  expect_hoa_error(kHeader + "State: 0\n1\n--END--\n", 8, "implicit labels");
  expect_hoa_error(kHeader + "State: 0\n[1] 1\n--END--\n", 8, "uses AP 1 but only 1 are declared");
  expect_hoa_error(kHeader + "State: 0\n[0 & ] 1\n--END--\n", 8, "ends early");
  expect_hoa_error(kHeader + "State: 0\n[0 | x] 1\n--END--\n", 8, "unexpected 'x'");
  expect_hoa_error(kHeader + "State: 0\n[(0 | 0] 1\n--END--\n", 8, "missing ')'");
  expect_hoa_error(kHeader + "State: 0\n[@a] 1\n--END--\n", 8, "aliases (@name)");
  expect_hoa_error(kHeader + "State: 0\n[0] 1&0\n--END--\n", 8, "expected a destination state");
  expect_hoa_error(kHeader + "State: 0\n[0] 1 & 0\n--END--\n", 8, "alternating automata");
  expect_hoa_error(kHeader + "State: 0\n[0] 5\n--END--\n", 9, "state 5 is out of range (States: 2)");
  expect_hoa_error(kHeader + "State: 0\n[0] 1 {1}\n--END--\n", 8, "only set 0");
  expect_hoa_error(kHeader + "State: 0 {0 1}\n[0] 1\n--END--\n", 7, "only set 0");
  expect_hoa_error(kHeader + "State: [0] 0\n[0] 1\n--END--\n", 7, "state labels");
  expect_hoa_error(kHeader + "State: 0\n[0 1\n--END--\n", 10, "missing ']'");
  expect_hoa_error(kHeader + "State: 0\n[0] 1 {0\n--END--\n", 10, "missing '}'");
  expect_hoa_error(kHeader + "State: 0 /* open\n[0] 1\n--END--\n", 7, "unterminated comment");
  expect_hoa_error(kHeader + "State: 0 \"name\n[0] 1\n--END--\n", 10, "unterminated string");
  expect_hoa_error(kHeader + "State: 0\n[0] 1\n", 9, "missing --END--");
  std::string names;
  for (int i = 0; i < 65; ++i) names += " \"p" + std::to_string(i) + "\"";
  expect_hoa_error("HOA: v1\nStart: 0\nAP: 65" + names + "\n", 3, "at most 64");
  // Errors are std::invalid_argument too.
  CHECK_THROWS_AS(from_hoa("HOA: v1\n"), std::invalid_argument);
}

TEST_CASE("HOA: numbers too large for an int are errors / not crashes", "[automata][io]") {
  // Found by reading io.cpp: LabelParser::atom calls std::stoi unguarded.
  for (const char* label : {"4294967296", "99999999999999999999"}) {
    INFO("label [" << label << "]");
    try {
      (void)from_hoa(kHeader + "State: 0\n[" + label + "] 1\n--END--\n");
      FAIL("accepted");
    } catch (const std::invalid_argument&) {
      SUCCEED();  // HoaError is one
    } catch (const std::exception& e) {
      FAIL("threw a " << typeid(e).name() << " that is not std::invalid_argument: " << e.what());
    }
  }
}

TEST_CASE("HOA: deeply nested labels are errors / not stack overflows", "[automata][io]") {
  // Hidden (run with "[hoa_deep]"): today this crashes the process (LabelParser recurses once
  // per '!' or '(' with no depth limit; 50000 levels overflow an 8 MB stack).
  for (const std::string& label : {std::string(1000000, '!') + "0", std::string(100000, '(') + "0" + std::string(100000, ')')}) {
    try {
      (void)from_hoa(kHeader + "State: 0\n[" + label + "] 1\n--END--\n");
    } catch (const std::invalid_argument&) {
    }
  }
  SUCCEED("no crash");
}

TEST_CASE("HOA fuzz: mutated texts parse or throw HoaError", "[automata][io][fuzz]") {
  TranslateOptions sb;
  sb.state_based = true;
  const std::vector<std::string> bases = {kSpotGFa, to_hoa(translate("G!o & GF g1 & F(g2 U g3)")),
                                          to_hoa(translate("(p U q) U r", sb)), to_hoa(translate("GF a -> GF b"))};
  const std::vector<std::string> tokens = {"State:", "States:", "Start:", "AP:", "Acceptance:", "--BODY--", "--END--",
                                           "HOA:", "v1", "{0}", "{1}", "{", "}", "[", "]", "[t]", "[f]", "[!0]", "[0&1]",
                                           "&", "|", "!", "(", ")", "\"", "/*", "*/", "@a", "Alias:", "0", "1", "7",
                                           "Inf(0)", "t", "\n", " ", "name:", "-1", "12"};
  const std::string alphabet = "0123456789 \n\t[]{}()&|!\"tf@/*-:abcHOASvBDYEN";
  const unsigned seed = 555u;
  std::mt19937 rng(seed);
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
  int parsed = 0, rejected = 0;
  for (int i = 0; i < 12000; ++i) {
    std::string text = bases[pick(bases.size())];
    const int mutations = 1 + static_cast<int>(pick(3));
    for (int m = 0; m < mutations; ++m) {
      const std::size_t pos = text.empty() ? 0 : pick(text.size() + 1);
      switch (pick(8)) {
        case 0: if (!text.empty() && pos < text.size()) text.erase(pos, 1); break;                         // delete a byte
        case 1: text.insert(pos, 1, alphabet[pick(alphabet.size())]); break;                               // insert a byte
        case 2: if (pos < text.size()) text[pos] = alphabet[pick(alphabet.size())]; break;                 // replace a byte
        case 3: text.insert(pos, tokens[pick(tokens.size())]); break;                                      // insert a token
        case 4: text = text.substr(0, pos); break;                                                         // truncate
        case 5: {                                                                                          // delete a line
          const std::size_t b = text.rfind('\n', pos ? pos - 1 : 0), e = text.find('\n', pos);
          const std::size_t from = b == std::string::npos ? 0 : b + 1;
          text.erase(from, (e == std::string::npos ? text.size() : e + 1) - from);
          break;
        }
        case 6: {                                                                                          // duplicate a line
          const std::size_t b = text.rfind('\n', pos ? pos - 1 : 0), e = text.find('\n', pos);
          const std::size_t from = b == std::string::npos ? 0 : b + 1;
          const std::string line = text.substr(from, (e == std::string::npos ? text.size() : e + 1) - from);
          text.insert(from, line);
          break;
        }
        default: if (pos < text.size()) text[pos] = static_cast<char>(rng() & 0xff); break;                // any byte
      }
    }
    try {
      const Buchi a = from_hoa(text);
      ++parsed;
      // What parses writes back to text that parses to the same shape.
      const Buchi b = from_hoa(to_hoa(a));
      if (b.num_states() != a.num_states() || b.num_edges() != a.num_edges())
        FAIL("seed " << seed << " case " << i << ": re-read changed the shape of\n" << text);
    } catch (const HoaError& e) {
      ++rejected;
      if (std::string(e.what()).rfind("HOA line ", 0) != 0) FAIL("seed " << seed << " case " << i << ": message without line: " << e.what());
    } catch (const std::invalid_argument&) {
      ++rejected;
    } catch (const std::exception& e) {
      FAIL("seed " << seed << " case " << i << ": " << typeid(e).name() << " (" << e.what() << ") on\n" << text);
    }
  }
  CHECK(parsed + rejected == 12000);
  CHECK(parsed > 500);
  CHECK(rejected > 500);
}

TEST_CASE("DOT output", "[automata][io]") {
  const Buchi tb = translate("G(!p | F q)");
  const std::string dot = to_dot(tb);
  CHECK_THAT(dot, Catch::StartsWith("digraph \"" + tb.name() + "\" {"));
  CHECK_THAT(dot, Catch::Contains("rankdir=LR"));
  CHECK_THAT(dot, Catch::Contains("init [shape=point]"));
  CHECK_THAT(dot, Catch::Contains("init -> 0;"));
  CHECK_THAT(dot, Catch::EndsWith("}\n"));
  CHECK(count(dot, " -> ") == tb.num_edges() + 1);
  if (!tb.is_state_based()) {
    CHECK_THAT(dot, Catch::Contains("penwidth=2.5"));
    CHECK_THAT(dot, Catch::Contains("bold edges are accepting"));
  }
  for (const Edge& e : tb.edges())
    CHECK_THAT(dot, Catch::Contains(std::to_string(e.src) + " -> " + std::to_string(e.dst) + " [label=\"" +
                                    e.guard.to_string(tb.aps()) + "\""));
  TranslateOptions sb;
  sb.state_based = true;
  const Buchi s = translate("GF a", sb);
  const std::string sdot = to_dot(s);
  CHECK(count(sdot, "doublecircle") == s.accepting_states().size());
  CHECK(count(sdot, "penwidth") == 0);
  // Quotes in names are escaped.
  CHECK_THAT(to_dot(translate("F \"Goal\"")), Catch::Contains("digraph \"F\\\"Goal\\\"\""));
}

TEST_CASE("never claim output", "[automata][io]") {
  const Buchi a = translate("GF a & G !b");
  const std::string nv = to_never(a);
  const Buchi s = to_state_based(a);
  CHECK_THAT(nv, Catch::StartsWith("never {"));
  CHECK_THAT(nv, Catch::EndsWith("}\n"));
  CHECK_THAT(nv, Catch::Contains("accept_"));
  CHECK((nv.find("T0_init:") != std::string::npos || nv.find("accept_init:") != std::string::npos));
  CHECK(count(nv, "  if\n") == count(nv, "  fi;\n"));
  std::size_t edges = 0;
  for (State q = 0; q < s.num_states(); ++q) edges += s.out(q).size();
  CHECK(count(nv, "  :: ") == edges);
  CHECK_THAT(nv, Catch::Contains("-> goto "));
  CHECK_THAT(nv, Catch::Contains("!b"));
  CHECK_THAT(nv, Catch::Contains("&&"));
  // The initial state comes first.
  CHECK(nv.find("_init:") < nv.find("_S"));
  CHECK_THAT(to_never(translate("true")), Catch::Contains(":: (1) -> goto accept_init"));
  CHECK_THAT(to_never(translate("false")), Catch::Contains("false;"));
}

TEST_CASE("JSON output parses and matches the automaton", "[automata][io]") {
  using nlohmann::json;
  for (const char* f : {"G!o & GF g1 & F(g2 | g3)", "FG p & GF q", "false"}) {
    for (bool state_based : {false, true}) {
      TranslateOptions opt;
      opt.state_based = state_based;
      const Buchi a = translate(f, opt);
      INFO(f << (state_based ? " (state-based)" : ""));
      json j;
      REQUIRE_NOTHROW(j = json::parse(to_json(a)));
      CHECK(j.at("name") == a.name());
      CHECK(j.at("aps").get<std::vector<std::string>>() == a.aps());
      CHECK(j.at("num_states") == a.num_states());
      CHECK(j.at("num_edges") == a.num_edges());
      CHECK(j.at("initial") == a.initial());
      CHECK(j.at("acceptance") == (a.is_state_based() ? "state" : "transition"));
      CHECK(j.at("accepting_states").get<std::vector<int>>() == a.accepting_states());
      CHECK(j.at("distance_to_acceptance").get<std::vector<int>>() == distance_to_acceptance(a));
      REQUIRE(j.at("edges").size() == a.num_edges());
      for (std::size_t e = 0; e < a.num_edges(); ++e) {
        const json& je = j["edges"][e];
        const Edge& ed = a.edges()[e];
        CHECK(je.at("src") == ed.src);
        CHECK(je.at("dst") == ed.dst);
        CHECK(je.at("accepting") == ed.accepting);
        CHECK(je.at("guard") == ed.guard.to_string(a.aps()));
        REQUIRE(je.at("cubes").size() == ed.guard.cubes().size());
        // The cubes rebuild the guard.
        Guard g;
        for (const json& c : je["cubes"]) {
          Cube cube;
          for (const auto& n : c.at("pos").get<std::vector<std::string>>()) cube.pos |= Letter{1} << a.ap_index(n);
          for (const auto& n : c.at("neg").get<std::vector<std::string>>()) cube.neg |= Letter{1} << a.ap_index(n);
          g = g | Guard::from_cube(cube);
        }
        CHECK(g == ed.guard);
      }
    }
  }
}
