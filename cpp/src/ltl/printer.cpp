#include "mvltl/ltl/printer.hpp"

#include <cctype>

namespace mvltl::ltl {
namespace {

// Binding strength, low to high, mirroring parser.cpp.
int level(Formula f) {
  switch (f->op) {
    case Op::Implies: case Op::Equiv: return 1;
    case Op::Or: return 2;
    case Op::Xor: return 3;
    case Op::And: return 4;
    case Op::U: case Op::R: case Op::W: case Op::M: return 5;
    case Op::Not: case Op::X: case Op::F: case Op::G: return 6;
    default: return 7;
  }
}

struct Syntax {
  const char* t; const char* f; const char* no; const char* x; const char* ev; const char* al;
  const char* u; const char* r; const char* w; const char* m; const char* imp; const char* eq;
  const char* xr; const char* an; const char* o;
};
const Syntax kSpot{"true", "false", "!", "X", "F", "G", " U ", " R ", " W ", " M ", " -> ", " <-> ", " xor ", " & ", " | "};
const Syntax kSpin{"true", "false", "!", "X", "<>", "[]", " U ", " V ", " W ", " M ", " -> ", " <-> ", " xor ", " && ", " || "};

void print(Formula f, const Syntax& s, std::string& out);

void print_child(Formula child, int parent_level, const Syntax& s, std::string& out) {
  const bool paren = level(child) <= parent_level && level(child) < 6;
  if (paren) out += '(';
  print(child, s, out);
  if (paren) out += ')';
}

void print(Formula f, const Syntax& s, std::string& out) {
  switch (f->op) {
    case Op::True: out += s.t; return;
    case Op::False: out += s.f; return;
    case Op::Ap: out += quote_ap(f->name); return;
    case Op::Not: case Op::X: case Op::F: case Op::G: {
      out += f->op == Op::Not ? s.no : f->op == Op::X ? s.x : f->op == Op::F ? s.ev : s.al;
      Formula k = f->kids[0];
      const bool paren = level(k) < 6;
      if (paren) out += '(';
      print(k, s, out);
      if (paren) out += ')';
      return;
    }
    default: break;
  }
  const char* sep = nullptr;
  switch (f->op) {
    case Op::U: sep = s.u; break;
    case Op::R: sep = s.r; break;
    case Op::W: sep = s.w; break;
    case Op::M: sep = s.m; break;
    case Op::Implies: sep = s.imp; break;
    case Op::Equiv: sep = s.eq; break;
    case Op::Xor: sep = s.xr; break;
    case Op::And: sep = s.an; break;
    default: sep = s.o; break;
  }
  bool first = true;
  for (Formula k : f->kids) {
    if (!first) out += sep;
    first = false;
    print_child(k, level(f), s, out);
  }
}

// SPIN has no W and M: a W b = b V (a || b), a M b = b U (a && b).
Formula spin_lower(Formula f) {
  std::vector<Formula> kids;
  for (Formula k : f->kids) kids.push_back(spin_lower(k));
  switch (f->op) {
    case Op::W: return mk_binary(Op::R, kids[1], mk_or(kids[0], kids[1]));
    case Op::M: return mk_binary(Op::U, kids[1], mk_and(kids[0], kids[1]));
    case Op::Not: case Op::X: case Op::F: case Op::G: return mk_unary(f->op, kids[0]);
    case Op::And: return mk_and(kids);
    case Op::Or: return mk_or(kids);
    case Op::U: case Op::R: case Op::Implies: case Op::Equiv: case Op::Xor: return mk_binary(f->op, kids[0], kids[1]);
    default: return f;
  }
}

}  // namespace

std::string quote_ap(const std::string& name) {
  bool plain = !name.empty() && ((name[0] >= 'a' && name[0] <= 'z') || name[0] == '_') &&
               name != "true" && name != "false" && name != "xor";
  for (char c : name) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  return plain ? name : "\"" + name + "\"";
}

std::string to_string(Formula f) {
  std::string out;
  print(f, kSpot, out);
  return out;
}

std::string to_spin_string(Formula f) {
  std::string out;
  print(spin_lower(f), kSpin, out);
  return out;
}

}  // namespace mvltl::ltl
