// mvplan: the standalone command-line front end of the C++ engine (JSON/HOA out).
// Subcommands: ltl2nba (translate a formula), plan (TL-RRT* on a spec file; see --help).
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/ltl/parser.hpp"

namespace {

constexpr const char* kUsage =
    "usage: mvplan <command> [options]\n"
    "\n"
    "commands:\n"
    "  ltl2nba FORMULA   translate an LTL formula to a Buchi automaton\n"
    "\n"
    "Run 'mvplan <command> --help' for the options of a command.\n";

constexpr const char* kLtl2nbaUsage =
    "usage: mvplan ltl2nba FORMULA [--format hoa|dot|json|never] [--state-based] [--no-simplify]\n"
    "\n"
    "Translate an LTL formula (Spot or SPIN syntax) to a Buchi automaton.\n"
    "\n"
    "options:\n"
    "  --format F      output format: hoa (default; HOA v1, readable by Spot), dot (Graphviz),\n"
    "                  json (docs/formats.md), never (Promela never claim)\n"
    "  --state-based   accepting states instead of accepting transitions\n"
    "  --no-simplify   skip the LTL rewriting before translation\n"
    "exit status: 0 on success, 2 on a malformed formula or bad option\n";

int usage_error(const std::string& msg, const char* usage) {
  std::cerr << "mvplan: error: " << msg << "\n\n" << usage;
  return 2;
}

int cmd_ltl2nba(const std::vector<std::string>& args) {
  std::string formula, format = "hoa";
  bool have_formula = false;
  mvltl::automata::TranslateOptions opt;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") { std::cout << kLtl2nbaUsage; return 0; }
    if (a == "--format" || a == "-f") {
      if (i + 1 >= args.size()) return usage_error("--format needs a value", kLtl2nbaUsage);
      format = args[++i];
    } else if (a.rfind("--format=", 0) == 0) {
      format = a.substr(9);
    } else if (a == "--state-based") {
      opt.state_based = true;
    } else if (a == "--no-simplify") {
      opt.simplify = false;
    } else if (!have_formula && (a.empty() || a[0] != '-' || a == "-" )) {
      formula = a;
      have_formula = true;
    } else if (!have_formula && a.size() > 1 && a[0] == '-' && a[1] != '-') {
      return usage_error("unknown option '" + a + "'", kLtl2nbaUsage);
    } else {
      return usage_error("unexpected argument '" + a + "'", kLtl2nbaUsage);
    }
  }
  if (!have_formula) return usage_error("missing FORMULA", kLtl2nbaUsage);
  if (format != "hoa" && format != "dot" && format != "json" && format != "never")
    return usage_error("unknown format '" + format + "' (expected hoa, dot, json or never)", kLtl2nbaUsage);
  try {
    const auto nba = mvltl::automata::translate(formula, opt);
    if (format == "hoa") std::cout << mvltl::automata::to_hoa(nba);
    else if (format == "dot") std::cout << mvltl::automata::to_dot(nba);
    else if (format == "json") std::cout << mvltl::automata::to_json(nba);
    else std::cout << mvltl::automata::to_never(nba);
  } catch (const mvltl::ltl::ParseError& e) {
    std::cerr << "mvplan: error: malformed formula at column " << e.column() << ": " << e.message() << "\n  "
              << formula << "\n  " << std::string(e.column() > 0 ? e.column() - 1 : 0, ' ') << "^\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "mvplan: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) { std::cerr << kUsage; return 2; }
  const std::string cmd = args[0];
  args.erase(args.begin());
  if (cmd == "-h" || cmd == "--help" || cmd == "help") { std::cout << kUsage; return 0; }
  if (cmd == "--version") { std::cout << "mvplan 0.1.0\n"; return 0; }
  try {
    if (cmd == "ltl2nba") return cmd_ltl2nba(args);
  } catch (const std::exception& e) {
    std::cerr << "mvplan: error: " << e.what() << "\n";
    return 1;
  }
  return usage_error("unknown command '" + cmd + "'", kUsage);
}
