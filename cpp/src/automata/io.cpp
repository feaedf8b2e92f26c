#include "mvltl/automata/io.hpp"

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mvltl/automata/analysis.hpp"
#include "mvltl/automata/reduce.hpp"

namespace mvltl::automata {
namespace {

std::string escape_quotes(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

// ---- HOA reading ---------------------------------------------------------------
class HoaLexer {
 public:
  explicit HoaLexer(const std::string& text) : s_(text) {}

  // Next whitespace-separated token; brackets, braces and quoted strings are one token.
  std::string next() {
    skip();
    if (i_ >= s_.size()) return {};
    const std::size_t start = i_;
    const char c = s_[i_];
    if (c == '"') {
      ++i_;
      while (i_ < s_.size() && s_[i_] != '"') i_ += s_[i_] == '\\' ? 2 : 1;
      if (i_ >= s_.size()) fail("unterminated string");
      ++i_;
    } else if (c == '[' || c == '{') {
      const char close = c == '[' ? ']' : '}';
      while (i_ < s_.size() && s_[i_] != close) ++i_;
      if (i_ >= s_.size()) fail(std::string("missing '") + close + "'");
      ++i_;
    } else {
      while (i_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[i_])) && s_[i_] != '[' && s_[i_] != '{' && s_[i_] != '"') ++i_;
    }
    return s_.substr(start, i_ - start);
  }
  std::string peek() {
    const std::size_t save = i_;
    std::string t = next();
    i_ = save;
    return t;
  }
  // Rest of the current line (for headers we skip).
  void skip_line() {
    while (i_ < s_.size() && s_[i_] != '\n') ++i_;
  }
  [[noreturn]] void fail(const std::string& what) const {
    int line = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) line += s_[k] == '\n';
    throw HoaError("HOA line " + std::to_string(line) + ": " + what);
  }

 private:
  void skip() {
    for (;;) {
      while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
      if (s_.compare(i_, 2, "/*") == 0) {
        const std::size_t e = s_.find("*/", i_ + 2);
        if (e == std::string::npos) fail("unterminated comment");
        i_ = e + 2;
        continue;
      }
      return;
    }
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

int to_int(HoaLexer& lex, const std::string& tok, const char* what) {
  if (tok.empty() || !std::all_of(tok.begin(), tok.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    lex.fail(std::string("expected ") + what + ", found '" + tok + "'");
  try {
    return std::stoi(tok);
  } catch (const std::exception&) {
    lex.fail(std::string(what) + " out of range: " + tok);
  }
}

// Label expressions: t f <int> ! & | ( )
class LabelParser {
 public:
  LabelParser(const std::string& s, int num_aps, HoaLexer& lex) : s_(s), num_aps_(num_aps), lex_(lex) {}
  Guard parse() {
    Guard g = disj();
    skip();
    if (i_ != s_.size()) lex_.fail("unexpected '" + s_.substr(i_) + "' in label [" + s_ + "]");
    return g;
  }

 private:
  void skip() { while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_; }
  Guard disj() {
    Guard g = conj();
    for (skip(); i_ < s_.size() && s_[i_] == '|'; skip()) { ++i_; g = g | conj(); }
    return g;
  }
  Guard conj() {
    Guard g = atom();
    for (skip(); i_ < s_.size() && s_[i_] == '&'; skip()) { ++i_; g = g & atom(); }
    return g;
  }
  Guard atom() {
    // Bound the recursion: a hostile label like [((((...0...)))] must not overflow the stack.
    struct Depth {
      int& d;
      HoaLexer& lex;
      Depth(int& depth, HoaLexer& l) : d(depth), lex(l) {
        if (++d > 1000) lex.fail("label nested too deeply");
      }
      ~Depth() { --d; }
    } depth(depth_, lex_);
    skip();
    if (i_ >= s_.size()) lex_.fail("label [" + s_ + "] ends early");
    const char c = s_[i_];
    if (c == '!') { ++i_; return !atom(); }
    if (c == 't') { ++i_; return Guard::truth(); }
    if (c == 'f') { ++i_; return Guard::falsity(); }
    if (c == '(') {
      ++i_;
      Guard g = disj();
      skip();
      if (i_ >= s_.size() || s_[i_] != ')') lex_.fail("missing ')' in label [" + s_ + "]");
      ++i_;
      return g;
    }
    if (std::isdigit(static_cast<unsigned char>(c))) {
      std::size_t j = i_;
      while (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) ++j;
      if (j - i_ > 4) lex_.fail("label [" + s_ + "] uses AP " + s_.substr(i_, j - i_) + " but only " + std::to_string(num_aps_) + " are declared");
      const int ap = std::stoi(s_.substr(i_, j - i_));
      i_ = j;
      if (ap >= num_aps_) lex_.fail("label [" + s_ + "] uses AP " + std::to_string(ap) + " but only " + std::to_string(num_aps_) + " are declared");
      return Guard::literal(ap, true);
    }
    if (c == '@') lex_.fail("aliases (@name) are not supported");
    lex_.fail(std::string("unexpected '") + c + "' in label [" + s_ + "]");
  }
  const std::string& s_;
  std::size_t i_ = 0;
  int num_aps_;
  HoaLexer& lex_;
  int depth_ = 0;
};

// The text of a quoted HOA string, with \" and \\ unescaped (the inverse of escape_quotes).
std::string unquote(const std::string& tok) {
  std::string out;
  for (std::size_t k = 1; k + 1 < tok.size(); ++k) {
    if (tok[k] == '\\' && k + 2 < tok.size()) ++k;
    out += tok[k];
  }
  return out;
}

bool parse_marks(HoaLexer& lex, const std::string& tok, bool all_accepting) {
  // "{0}" or "{}" — we accept only set 0 (Büchi).
  const std::string inner = tok.substr(1, tok.size() - 2);
  std::istringstream in(inner);
  std::string m;
  bool acc = false;
  while (in >> m) {
    if (m != "0") lex.fail("acceptance mark {" + inner + "}: only set 0 exists in Büchi acceptance");
    acc = true;
  }
  return acc || all_accepting;
}

}  // namespace

std::string to_hoa(const Buchi& a) {
  const bool sb = a.is_state_based();
  std::ostringstream o;
  o << "HOA: v1\n";
  if (!a.name().empty()) o << "name: \"" << escape_quotes(a.name()) << "\"\n";
  o << "States: " << a.num_states() << "\nStart: " << a.initial() << "\nAP: " << a.aps().size();
  for (const auto& ap : a.aps()) o << " \"" << escape_quotes(ap) << '"';
  o << "\nacc-name: Buchi\nAcceptance: 1 Inf(0)\nproperties: trans-labels explicit-labels "
    << (sb ? "state-acc" : "trans-acc") << "\ntool: \"mvltl\"\n--BODY--\n";
  const auto accepting = a.accepting_states();
  for (State q = 0; q < a.num_states(); ++q) {
    o << "State: " << q;
    if (sb && std::find(accepting.begin(), accepting.end(), q) != accepting.end()) o << " {0}";
    o << '\n';
    for (int e : a.out(q)) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      o << '[' << ed.guard.to_hoa() << "] " << ed.dst;
      if (!sb && ed.accepting) o << " {0}";
      o << '\n';
    }
  }
  o << "--END--\n";
  return o.str();
}

Buchi from_hoa(const std::string& text) {
  HoaLexer lex(text);
  std::string tok = lex.next();
  if (tok != "HOA:") lex.fail("expected 'HOA: v1' at the start");
  if (lex.next() != "v1") lex.fail("only HOA version v1 is supported");
  int num_states = -1, start = -1, num_aps = -1;
  std::vector<std::string> aps;
  std::string name;
  bool buchi = false, all_accepting = false;
  for (tok = lex.next(); tok != "--BODY--"; tok = lex.next()) {
    if (tok.empty()) lex.fail("missing --BODY--");
    if (tok == "States:") {
      num_states = to_int(lex, lex.next(), "a number of states");
      if (num_states > 10'000'000) lex.fail("States: " + std::to_string(num_states) + " is more than this reader supports (10^7)");
    } else if (tok == "Start:") {
      if (start >= 0) lex.fail("several initial states are not supported");
      start = to_int(lex, lex.next(), "an initial state");
      if (lex.peek() == "&") lex.fail("alternating initial states are not supported");
    } else if (tok == "AP:") {
      num_aps = to_int(lex, lex.next(), "a number of atomic propositions");
      for (int i = 0; i < num_aps; ++i) {
        std::string ap = lex.next();
        if (ap.size() < 2 || ap.front() != '"') lex.fail("expected a quoted AP name");
        std::string name = unquote(ap);
        // Two indices for one name would make "l1 & !l1" a guard that reads as true.
        if (std::find(aps.begin(), aps.end(), name) != aps.end()) lex.fail("the AP \"" + name + "\" is listed twice");
        aps.push_back(std::move(name));
      }
      if (num_aps > kMaxAps) lex.fail("at most 64 atomic propositions are supported");
    } else if (tok == "Acceptance:") {
      const int sets = to_int(lex, lex.next(), "a number of acceptance sets");
      std::string cond = lex.next();
      if (sets == 0 && cond == "t") all_accepting = true;
      else if (sets == 1 && cond == "Inf(0)") buchi = true;
      else lex.fail("unsupported acceptance '" + std::to_string(sets) + " " + cond + "' (expected Büchi: '1 Inf(0)')");
    } else if (tok == "name:") {
      std::string n = lex.next();
      name = n.size() >= 2 && n.front() == '"' ? unquote(n) : n;
    } else if (tok == "Alias:") {
      lex.fail("aliases are not supported");
    } else {
      lex.skip_line();  // acc-name, properties, tool, and other optional headers
    }
  }
  if (!buchi && !all_accepting) lex.fail("missing 'Acceptance:' header");
  if (num_aps < 0) { num_aps = 0; }
  if (start < 0) lex.fail("missing 'Start:' header (an automaton without initial state is empty)");
  // Body: first pass into a list, since States: may be absent.
  struct RawEdge { int src, dst; Guard g; bool acc; };
  std::vector<RawEdge> raw;
  int max_state = start;
  int cur = -1;
  bool cur_acc = false;
  for (tok = lex.next(); tok != "--END--"; tok = lex.next()) {
    if (tok.empty()) lex.fail("missing --END--");
    if (tok == "State:") {
      std::string t = lex.next();
      if (!t.empty() && t.front() == '[') lex.fail("state labels are not supported (use transition labels)");
      cur = to_int(lex, t, "a state number");
      max_state = std::max(max_state, cur);
      cur_acc = false;
      if (!lex.peek().empty() && lex.peek().front() == '"') lex.next();  // state name
      if (!lex.peek().empty() && lex.peek().front() == '{') cur_acc = parse_marks(lex, lex.next(), false);
      continue;
    }
    if (cur < 0) lex.fail("edge before the first 'State:'");
    if (tok.front() != '[') lex.fail("implicit labels are not supported: expected '[label]', found '" + tok + "'");
    Guard g = LabelParser(tok.substr(1, tok.size() - 2), num_aps, lex).parse();
    std::string d = lex.next();
    const int dst = to_int(lex, d, "a destination state");
    if (lex.peek() == "&") lex.fail("alternating automata are not supported");
    bool acc = cur_acc || all_accepting;
    if (!lex.peek().empty() && lex.peek().front() == '{') acc = parse_marks(lex, lex.next(), all_accepting) || cur_acc;
    max_state = std::max(max_state, dst);
    raw.push_back({cur, dst, g, acc});
  }
  if (num_states < 0) num_states = max_state + 1;
  if (max_state >= num_states) lex.fail("state " + std::to_string(max_state) + " is out of range (States: " + std::to_string(num_states) + ")");
  Buchi a(aps, num_states, start);
  a.set_name(name);
  for (const RawEdge& e : raw) a.add_edge(e.src, e.dst, e.g, e.acc);
  return a;
}

std::string to_dot(const Buchi& a) {
  const bool sb = a.is_state_based();
  const auto accepting = a.accepting_states();
  std::ostringstream o;
  o << "digraph \"" << escape_quotes(a.name()) << "\" {\n  rankdir=LR;\n  node [shape=circle, fontname=\"Helvetica\"];\n"
    << "  edge [fontname=\"Helvetica\", fontsize=10];\n  label=\"" << escape_quotes(a.name())
    << (sb ? "" : "\\n(bold edges are accepting)") << "\";\n  labelloc=\"t\";\n  init [shape=point];\n  init -> "
    << a.initial() << ";\n";
  for (State q = 0; q < a.num_states(); ++q) {
    const bool acc = sb && std::find(accepting.begin(), accepting.end(), q) != accepting.end();
    o << "  " << q << " [label=\"" << q << "\"" << (acc ? ", shape=doublecircle" : "") << "];\n";
  }
  for (const Edge& e : a.edges()) {
    o << "  " << e.src << " -> " << e.dst << " [label=\"" << escape_quotes(e.guard.to_string(a.aps())) << "\"";
    if (!sb && e.accepting) o << ", penwidth=2.5, color=\"#1a7f37\"";
    o << "];\n";
  }
  o << "}\n";
  return o.str();
}

std::string to_never(const Buchi& in) {
  const Buchi a = to_state_based(in);
  const auto accepting = a.accepting_states();
  auto is_acc = [&](State q) { return std::find(accepting.begin(), accepting.end(), q) != accepting.end(); };
  auto label = [&](State q) {
    const std::string base = q == a.initial() ? "init" : "S" + std::to_string(q);
    return (is_acc(q) ? "accept_" : "T0_") + base;
  };
  std::ostringstream o;
  o << "never { /* " << a.name() << " */\n";
  std::vector<State> order{a.initial()};
  for (State q = 0; q < a.num_states(); ++q)
    if (q != a.initial()) order.push_back(q);
  for (State q : order) {
    o << label(q) << ":\n";
    if (a.out(q).empty()) {
      o << "  false;\n";
      continue;
    }
    o << "  if\n";
    for (int e : a.out(q)) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      std::string cond;
      if (ed.guard.is_true()) cond = "(1)";
      for (const Cube& c : ed.guard.cubes()) {
        if (ed.guard.is_true()) break;
        if (!cond.empty()) cond += " || ";
        cond += '(';
        bool first = true;
        for (int i = 0; i < kMaxAps; ++i) {
          const std::uint64_t bit = std::uint64_t{1} << i;
          if (!((c.pos | c.neg) & bit)) continue;
          if (!first) cond += " && ";
          first = false;
          cond += (c.neg & bit ? "!" : "") + a.aps()[static_cast<std::size_t>(i)];
        }
        cond += ')';
      }
      o << "  :: " << cond << " -> goto " << label(ed.dst) << '\n';
    }
    o << "  fi;\n";
  }
  o << "}\n";
  return o.str();
}

std::string to_json(const Buchi& a) {
  using nlohmann::json;
  json j;
  j["name"] = a.name();
  j["aps"] = a.aps();
  j["num_states"] = a.num_states();
  j["num_edges"] = a.num_edges();
  j["initial"] = a.initial();
  j["acceptance"] = a.is_state_based() ? "state" : "transition";
  j["accepting_states"] = a.accepting_states();
  json edges = json::array();
  for (const Edge& e : a.edges()) {
    json cubes = json::array();
    for (const Cube& c : e.guard.cubes()) {
      json pos = json::array(), neg = json::array();
      for (int i = 0; i < kMaxAps; ++i) {
        if (c.pos >> i & 1) pos.push_back(a.aps()[static_cast<std::size_t>(i)]);
        if (c.neg >> i & 1) neg.push_back(a.aps()[static_cast<std::size_t>(i)]);
      }
      cubes.push_back({{"pos", pos}, {"neg", neg}});
    }
    edges.push_back({{"src", e.src}, {"dst", e.dst}, {"guard", e.guard.to_string(a.aps())},
                     {"accepting", e.accepting}, {"cubes", cubes}});
  }
  j["edges"] = edges;
  j["distance_to_acceptance"] = distance_to_acceptance(a);
  return j.dump(2) + "\n";
}

}  // namespace mvltl::automata
