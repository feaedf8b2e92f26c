#include "mvltl/ltl/parser.hpp"

#include <cctype>
#include <vector>

namespace mvltl::ltl {
namespace {

enum class Tok { End, Ident, True, False, LParen, RParen, Not, X, F, G, U, R, W, M, And, Or, Xor, Implies, Equiv };

struct Token {
  Tok kind;
  std::size_t column;  // 1-based
  std::string text;
};

const char* describe(Tok t) {
  switch (t) {
    case Tok::End: return "the end of the formula";
    case Tok::Ident: return "an atomic proposition";
    case Tok::True: case Tok::False: return "a constant";
    case Tok::LParen: return "'('";
    case Tok::RParen: return "')'";
    default: return "an operator";
  }
}

bool ident_start(char c) { return (c >= 'a' && c <= 'z') || c == '_'; }
bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

std::vector<Token> lex(const std::string& s) {
  std::vector<Token> out;
  std::size_t i = 0;
  auto push = [&](Tok k, std::size_t len, std::string text = {}) {
    out.push_back({k, i + 1, std::move(text)});
    i += len;
  };
  auto starts = [&](const char* p) { return s.compare(i, std::char_traits<char>::length(p), p) == 0; };
  while (i < s.size()) {
    const char c = s[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') { ++i; continue; }
    if (ident_start(c)) {
      std::size_t j = i;
      while (j < s.size() && ident_char(s[j])) ++j;
      std::string word = s.substr(i, j - i);
      if (word == "true") push(Tok::True, j - i);
      else if (word == "false") push(Tok::False, j - i);
      else if (word == "xor") push(Tok::Xor, j - i);
      else push(Tok::Ident, j - i, word);
      continue;
    }
    if (c == '"') {
      std::size_t j = s.find('"', i + 1);
      if (j == std::string::npos) throw ParseError(i + 1, "unterminated quoted atomic proposition (expected a closing '\"')");
      if (j == i + 1) throw ParseError(i + 1, "empty quoted atomic proposition");
      push(Tok::Ident, j + 1 - i, s.substr(i + 1, j - i - 1));
      continue;
    }
    if (starts("<->")) { push(Tok::Equiv, 3); continue; }
    if (starts("<=>")) { push(Tok::Equiv, 3); continue; }
    if (starts("->")) { push(Tok::Implies, 2); continue; }
    if (starts("=>")) { push(Tok::Implies, 2); continue; }
    if (starts("[]")) { push(Tok::G, 2); continue; }
    if (starts("<>")) { push(Tok::F, 2); continue; }
    if (starts("&&")) { push(Tok::And, 2); continue; }
    if (starts("||")) { push(Tok::Or, 2); continue; }
    if (starts("/\\")) { push(Tok::And, 2); continue; }
    if (starts("\\/")) { push(Tok::Or, 2); continue; }
    switch (c) {
      case '(': push(Tok::LParen, 1); continue;
      case ')': push(Tok::RParen, 1); continue;
      case '!': case '~': push(Tok::Not, 1); continue;
      case '&': case '*': push(Tok::And, 1); continue;
      case '|': case '+': push(Tok::Or, 1); continue;
      case '^': push(Tok::Xor, 1); continue;
      case '1': push(Tok::True, 1); continue;
      case '0': push(Tok::False, 1); continue;
      case 'X': push(Tok::X, 1); continue;
      case 'F': push(Tok::F, 1); continue;
      case 'G': push(Tok::G, 1); continue;
      case 'U': push(Tok::U, 1); continue;
      case 'R': case 'V': push(Tok::R, 1); continue;
      case 'W': push(Tok::W, 1); continue;
      case 'M': push(Tok::M, 1); continue;
      default: break;
    }
    std::string shown = std::isprint(static_cast<unsigned char>(c)) ? std::string("'") + c + "'"
                                                                     : "byte " + std::to_string(static_cast<unsigned char>(c));
    throw ParseError(i + 1, "unexpected character " + shown +
                                " (expected an atomic proposition [a-z_][A-Za-z0-9_]*, a constant, an operator or a parenthesis)");
  }
  out.push_back({Tok::End, s.size() + 1, {}});
  return out;
}

class Parser {
 public:
  explicit Parser(std::vector<Token> toks) : toks_(std::move(toks)) {}

  Formula parse_all() {
    Formula f = implication();
    if (peek().kind != Tok::End)
      throw ParseError(peek().column, std::string("unexpected ") + describe(peek().kind) +
                                          " (expected a binary operator or the end of the formula)");
    return f;
  }

 private:
  static constexpr int kMaxDepth = 2000;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  int depth_ = 0;

  const Token& peek() const { return toks_[pos_]; }
  const Token& next() { return toks_[pos_++]; }

  struct DepthGuard {
    Parser& p;
    explicit DepthGuard(Parser& parser) : p(parser) {
      if (++p.depth_ > kMaxDepth) throw ParseError(p.peek().column, "formula nested too deeply (at most " + std::to_string(kMaxDepth) +
                                                                      " nested operators or parentheses)");
    }
    ~DepthGuard() { --p.depth_; }
  };

  Formula implication() {
    DepthGuard guard(*this);
    Formula left = disjunction();
    const Tok k = peek().kind;
    if (k == Tok::Implies || k == Tok::Equiv) {
      next();
      Formula right = implication();
      return mk_binary(k == Tok::Implies ? Op::Implies : Op::Equiv, left, right);
    }
    return left;
  }

  Formula disjunction() {
    Formula left = exclusive_or();
    while (peek().kind == Tok::Or) {
      next();
      left = mk_or(left, exclusive_or());
    }
    return left;
  }

  // As in Spot, xor binds tighter than | and looser than &.
  Formula exclusive_or() {
    Formula left = conjunction();
    while (peek().kind == Tok::Xor) {
      next();
      left = mk_binary(Op::Xor, left, conjunction());
    }
    return left;
  }

  Formula conjunction() {
    Formula left = temporal();
    while (peek().kind == Tok::And) {
      next();
      left = mk_and(left, temporal());
    }
    return left;
  }

  Formula temporal() {
    DepthGuard guard(*this);
    Formula left = unary();
    Op op;
    switch (peek().kind) {
      case Tok::U: op = Op::U; break;
      case Tok::R: op = Op::R; break;
      case Tok::W: op = Op::W; break;
      case Tok::M: op = Op::M; break;
      default: return left;
    }
    next();
    return mk_binary(op, left, temporal());
  }

  Formula unary() {
    DepthGuard guard(*this);
    const Token& t = peek();
    switch (t.kind) {
      case Tok::Not: next(); return mk_not(unary());
      case Tok::X: next(); return mk_unary(Op::X, unary());
      case Tok::F: next(); return mk_unary(Op::F, unary());
      case Tok::G: next(); return mk_unary(Op::G, unary());
      default: return atom();
    }
  }

  Formula atom() {
    const Token& t = next();
    switch (t.kind) {
      case Tok::Ident: return mk_ap(t.text);
      case Tok::True: return mk_true();
      case Tok::False: return mk_false();
      case Tok::LParen: {
        Formula f = implication();
        if (peek().kind != Tok::RParen)
          throw ParseError(peek().column, std::string("expected ')' to close the '(' at column ") +
                                              std::to_string(t.column) + ", found " + describe(peek().kind));
        next();
        return f;
      }
      default:
        throw ParseError(t.column, std::string("expected a formula (an atomic proposition, a constant, '(' or a "
                                               "unary operator), found ") + describe(t.kind));
    }
  }
};

}  // namespace

Formula parse(const std::string& text) { return Parser(lex(text)).parse_all(); }

}  // namespace mvltl::ltl
