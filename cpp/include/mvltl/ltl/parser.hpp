#pragma once
/// \file parser.hpp
/// LTL parser for Spot syntax (`G F X U R W M ! & | -> <-> xor true false 1 0 && ||`)
/// and LTL2BA/SPIN syntax (`[] <> V`, `/\ \/`). Atomic propositions are
/// `[a-z_][A-Za-z0-9_]*` or double-quoted strings; operators may be glued (`GFa`).
///
/// Precedence, low to high (as Spot): `-> <->` (right-assoc), `|` (left), `xor` (left),
/// `&` (left), `U R W M V` (right-assoc), unary `! X F G [] <>`.
#include <stdexcept>
#include <string>

#include "mvltl/ltl/formula.hpp"

namespace mvltl::ltl {

/// A malformed formula: `column()` is 1-based, `what()` says what was found and expected.
class ParseError : public std::invalid_argument {
 public:
  ParseError(std::size_t column, const std::string& message)
      : std::invalid_argument("column " + std::to_string(column) + ": " + message),
        column_(column), message_(message) {}
  std::size_t column() const { return column_; }
  const std::string& message() const { return message_; }

 private:
  std::size_t column_;
  std::string message_;
};

/// Parses `text`; throws ParseError. Linear time. Nesting is bounded (about 660 levels of
/// parentheses, 2000 recursion levels) so that hostile input cannot overflow the stack.
Formula parse(const std::string& text);

}  // namespace mvltl::ltl
