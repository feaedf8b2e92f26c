// mvplan: the standalone command-line front end of the C++ engine (JSON/HOA out).
// Subcommands: ltl2nba (translate a formula), plan (TL-RRT* on a spec file; see --help).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/ltl/formula.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/planning/plan_json.hpp"
#include "mvltl/planning/request.hpp"
#include "mvltl/spec/spec.hpp"

namespace {

constexpr const char* kUsage =
    "usage: mvplan <command> [options]\n"
    "\n"
    "commands:\n"
    "  ltl2nba FORMULA   translate an LTL formula to a Buchi automaton\n"
    "  plan SPEC         minimum-violation TL-RRT* plan for a workspace + task file (JSON out)\n"
    "\n"
    "Run 'mvplan <command> --help' for the options of a command.\n";

constexpr const char* kLtl2nbaUsage =
    "usage: mvplan ltl2nba FORMULA [--format hoa|dot|json|never] [--state-based] [--no-simplify]\n"
    "                      [--max-states N] [--max-edges N] [--time-limit S]\n"
    "\n"
    "Translate an LTL formula (Spot or SPIN syntax) to a Buchi automaton.\n"
    "\n"
    "options:\n"
    "  --format F      output format: hoa (default; HOA v1, readable by Spot), dot (Graphviz),\n"
    "                  json (docs/formats.md), never (Promela never claim)\n"
    "  --state-based   accepting states instead of accepting transitions\n"
    "  --no-simplify   skip the LTL rewriting before translation\n"
    "  --max-states N  stop when an automaton of the translation exceeds N states (default 20000;\n"
    "                  0: no limit)\n"
    "  --max-edges N   the same for edges (default 200000; 0: no limit)\n"
    "  --time-limit S  stop after S seconds (default: none)\n"
    "exit status: 0 on success, 2 on a malformed formula, a bad option or a limit reached\n";

constexpr const char* kPlanUsage =
    "usage: mvplan plan SPEC [--task LTL | --nba FILE.hoa] [--out PLAN.json] [--seed N]\n"
    "                        [--iterations N] [--time-limit S] [--no-relax] [--beta B] [--step S]\n"
    "                        [--no-certify] [--quiet]\n"
    "\n"
    "Plan a minimally-violating lasso path (TL-RRT* on the relaxed product automaton) for the\n"
    "workspace and task of SPEC (YAML or JSON, docs/spec_format.md) and write the plan JSON\n"
    "(docs/formats.md) to PLAN.json or stdout. Options override the spec's `planner:` keys.\n"
    "\n"
    "options:\n"
    "  --task LTL        plan for this formula instead of the spec's task\n"
    "  --nba FILE.hoa    plan with this Buchi automaton (HOA v1) instead of translating the task;\n"
    "                    its APs must be defined by the spec\n"
    "  --out FILE        write the plan JSON to FILE (default: stdout)\n"
    "  --seed N          random seed (same seed and no time limit: same plan)\n"
    "  --iterations N    iteration budget of the prefix and suffix trees\n"
    "  --time-limit S    stop after S seconds (wall clock) even if iterations remain\n"
    "  --no-relax        standard product (feasible plans only): an infeasible task gives no plan\n"
    "  --beta B          weighted objective length + B * violation, B > 0 (inf: lexicographic, violation\n"
    "                    first; the default unless the spec sets beta)\n"
    "  --step S          steering step eta (workspace units)\n"
    "  --no-certify      skip the violation certificate (lower bound and witness, docs/planner.md)\n"
    "  --quiet           no progress and no summary on stderr\n"
    "\n"
    "Ctrl-C stops planning early and writes the best plan found so far.\n"
    "The summary line says whether the plan's violation meets its certified lower bound\n"
    "(\"minimal\"); a plan above its bound gets a warning and exit status 4. The plan file is\n"
    "replaced atomically (a temporary file, then a rename): an interrupted run leaves the\n"
    "previous file intact.\n"
    "exit status: 0 a plan was found (minimal, or no certificate), 4 a plan was found above its\n"
    "             lower bound, 3 no plan was found (the JSON has found = false), 2 bad input\n"
    "             (spec, formula, automaton or option; a limit of docs/spec_format.md) or out\n"
    "             of memory, 1 internal error\n";

int usage_error(const std::string& msg, const char* usage) {
  std::cerr << "mvplan: error: " << msg << "\n\n" << usage;
  return 2;
}

// Strict number parsing: the whole string must be the number.
template <class T>
std::optional<T> parse_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  try {
    std::size_t used = 0;
    T v{};
    if constexpr (std::is_same_v<T, double>) v = std::stod(text, &used);
    else if constexpr (std::is_same_v<T, std::uint64_t>) {
      if (text[0] == '-') return std::nullopt;
      v = std::stoull(text, &used);
    } else v = static_cast<T>(std::stoll(text, &used));
    if (used != text.size()) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// "max_states" -> "max-states": the CLI flag of a TranslateOptions budget.
std::string dashed(std::string name) {
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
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
    } else if (a.rfind("--max-states", 0) == 0 || a.rfind("--max-edges", 0) == 0 || a.rfind("--time-limit", 0) == 0) {
      const auto eq = a.find('=');
      const std::string name = a.substr(0, eq);
      std::string value;
      if (eq != std::string::npos) value = a.substr(eq + 1);
      else if (i + 1 < args.size()) value = args[++i];
      else return usage_error(name + " needs a value", kLtl2nbaUsage);
      if (name == "--time-limit") {
        const auto v = parse_number<double>(value);
        if (!v || !(*v > 0) || !std::isfinite(*v))
          return usage_error(name + ": expected a positive number of seconds, got '" + value + "'", kLtl2nbaUsage);
        opt.time_limit = *v;
      } else if (name == "--max-states" || name == "--max-edges") {
        const auto v = parse_number<std::int64_t>(value);
        if (!v || *v < 0 || *v > (name == "--max-states" ? std::int64_t{INT32_MAX} : std::int64_t{INT64_MAX}))
          return usage_error(name + ": expected a non-negative integer, got '" + value + "'", kLtl2nbaUsage);
        if (name == "--max-states") opt.max_states = static_cast<int>(*v);
        else opt.max_edges = static_cast<long>(*v);
      } else {
        return usage_error("unknown option '" + a + "'", kLtl2nbaUsage);
      }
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
    std::cerr << "mvplan: error: " << mvltl::spec::formula_error_text(formula, e.column(), e.message()) << "\n";
    return 2;
  } catch (const mvltl::automata::TranslationLimit& e) {
    std::cerr << "mvplan: error: " << e.what() << " (raise it with --" << dashed(e.limit()) << ")\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "mvplan: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// ---------------------------------------------------------------- mvplan plan

std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills
}

// The temporary file being written, for the SIGTERM / SIGHUP handler to remove (a terminated
// write left hidden .plan.json.XXXXXX files); empty outside a write.
char g_writing[4096] = {0};

extern "C" void on_terminate(int sig) {
  if (g_writing[0]) ::unlink(g_writing);  // async-signal-safe
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// Writes `text` to `path` atomically: a temporary file in the same folder, synced,
// then renamed over the target, so a kill or a full disk leaves the previous file intact, and
// SIGTERM or SIGHUP during the write no temporary file (SIGKILL can leave one).
std::string write_atomically(const std::string& requested, const std::string& text) {
  // A symbolic link: replace the file it names (the link stays a link). A device, FIFO or
  // folder is refused: a rename over /dev/null would replace the device itself.
  std::string path = requested;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    if (char* real = ::realpath(path.c_str(), nullptr)) {
      path = real;
      std::free(real);
    }
  }
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return path + " is not a regular file (a device, FIFO or folder); choose another output path";
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  std::string tmp = dir + (slash == std::string::npos ? "/." : ".") + name + ".XXXXXX";
  if (tmp.size() >= sizeof g_writing) return path + ": the path is too long";
  std::signal(SIGTERM, on_terminate);
  std::signal(SIGHUP, on_terminate);
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) return std::string("cannot create a temporary file in ") + dir + " (" + std::strerror(errno) + ")";
  std::memcpy(g_writing, tmp.c_str(), tmp.size() + 1);
  struct Written {  // the temporary file is renamed or removed on every way out
    ~Written() { g_writing[0] = 0; }
  } written;
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);  // as a plain open() would: mkstemp makes it 0600
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  const int write_errno = errno;
  const bool ok = done == text.size() && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = !ok ? write_errno : errno;
    ::unlink(tmp.c_str());
    return std::string("cannot write the plan (") + std::strerror(err) + "); the previous file, if any, is unchanged";
  }
  return {};
}

struct PlanArgs {
  std::string spec_path, out_path, task, nba_path;
  bool have_spec = false, have_task = false, have_nba = false, quiet = false, no_relax = false, no_certify = false;
  std::optional<std::uint64_t> seed;
  std::optional<std::int64_t> iterations;
  std::optional<double> time_limit, beta, step;
};

// Parses the options of `plan`; returns an exit status >= 0 to stop (help, error), -1 to go on.
int parse_plan_args(const std::vector<std::string>& args, PlanArgs& p) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i], value;
    bool inline_value = false;
    if (a.rfind("--", 0) == 0) {
      const auto eq = a.find('=');
      if (eq != std::string::npos) value = a.substr(eq + 1), a = a.substr(0, eq), inline_value = true;
    }
    auto take = [&]() -> bool {
      if (inline_value) return true;
      if (i + 1 >= args.size()) return false;
      value = args[++i];
      return true;
    };
    auto missing = [&]() { return usage_error(a + " needs a value", kPlanUsage); };
    auto bad = [&](const char* expected) {
      return usage_error(a + ": expected " + expected + ", got '" + value + "'", kPlanUsage);
    };
    if (a == "-h" || a == "--help") { std::cout << kPlanUsage; return 0; }
    if (a == "--quiet" || a == "-q") {
      p.quiet = true;
    } else if (a == "--no-relax") {
      p.no_relax = true;
    } else if (a == "--no-certify") {
      p.no_certify = true;
    } else if (a == "--task") {
      if (!take()) return missing();
      p.task = value, p.have_task = true;
    } else if (a == "--nba") {
      if (!take()) return missing();
      p.nba_path = value, p.have_nba = true;
    } else if (a == "--out" || a == "-o") {
      if (!take()) return missing();
      p.out_path = value;
    } else if (a == "--seed") {
      if (!take()) return missing();
      p.seed = parse_number<std::uint64_t>(value);
      if (!p.seed) return bad("a non-negative integer");
    } else if (a == "--iterations") {
      if (!take()) return missing();
      p.iterations = parse_number<std::int64_t>(value);
      if (!p.iterations || *p.iterations < 0) return bad("a non-negative integer");
    } else if (a == "--time-limit") {
      if (!take()) return missing();
      p.time_limit = parse_number<double>(value);
      if (!p.time_limit || !(*p.time_limit > 0) || std::isnan(*p.time_limit)) return bad("a positive number of seconds");
    } else if (a == "--beta") {
      if (!take()) return missing();
      p.beta = parse_number<double>(value);
      if (!p.beta || std::isnan(*p.beta) || !(*p.beta > 0)) return bad("a number > 0 or inf");
    } else if (a == "--step") {
      if (!take()) return missing();
      p.step = parse_number<double>(value);
      if (!p.step || !(*p.step > 0) || !std::isfinite(*p.step)) return bad("a positive number");
    } else if (!p.have_spec && (a.empty() || a[0] != '-')) {
      p.spec_path = a, p.have_spec = true;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option '" + a + "'", kPlanUsage);
    } else {
      return usage_error("unexpected argument '" + a + "'", kPlanUsage);
    }
  }
  if (!p.have_spec) return usage_error("missing SPEC", kPlanUsage);
  if (p.have_task && p.have_nba) return usage_error("--task and --nba exclude each other", kPlanUsage);
  return -1;
}

// The request of `plan`: the option overrides and --task, or --nba read from its file.
// Prints the error and returns nothing when the file cannot be read.
std::optional<mvltl::planning::PlanRequest> plan_request(const PlanArgs& p) {
  mvltl::planning::PlanRequest r;
  r.seed = p.seed, r.iterations = p.iterations, r.time_limit = p.time_limit, r.beta = p.beta, r.step = p.step;
  if (p.no_relax) r.relax = false;
  if (p.no_certify) r.certify = false;
  if (p.have_task) r.task = p.task;
  if (p.have_nba) {
    try {
      r.nba_hoa = mvltl::spec::read_input_file(p.nba_path);
    } catch (const mvltl::spec::SpecError& e) {
      std::cerr << "mvplan: error: " << e.what() << "\n";
      return std::nullopt;
    }
  }
  return r;
}

// The automaton to plan with (PlanSetup::setup: --nba, --task or the spec's task). Prints
// the error, naming where it is, and returns false on bad input.
bool setup_task(mvltl::planning::PlanSetup& setup, const PlanArgs& p) {
  namespace sp = mvltl::spec;
  const sp::Spec& spec = setup.spec();
  const std::string where = p.have_task ? std::string("--task: ") : spec.source + ": task: ";
  try {
    setup.setup();
    return true;
  } catch (const mvltl::automata::HoaError& e) {
    std::cerr << "mvplan: error: " << p.nba_path << ": " << e.what() << "\n";
  } catch (const mvltl::ltl::ParseError& e) {
    std::cerr << "mvplan: error: " << where << sp::formula_error_text(spec.task, e.column(), e.message()) << "\n";
  } catch (const sp::SpecError& e) {
    if (p.have_nba)
      std::cerr << "mvplan: error: " << p.nba_path << ": the automaton's " << e.problem() << " (in " << spec.source << ")\n";
    else
      std::cerr << "mvplan: error: " << (p.have_task ? "--task: " + e.problem() : std::string(e.what())) << "\n";
  } catch (const std::invalid_argument& e) {  // e.g. more than 64 APs
    std::cerr << "mvplan: error: " << where << e.what() << "\n";
  } catch (const mvltl::automata::TranslationLimit& e) {
    std::cerr << "mvplan: error: " << where << e.what() << " (mvplan ltl2nba --" << dashed(e.limit())
              << " tries other limits; plan with --nba FILE.hoa)\n";
  }
  return false;
}

int cmd_plan(const std::vector<std::string>& args) {
  namespace sp = mvltl::spec;
  namespace pl = mvltl::planning;
  PlanArgs p;
  if (const int rc = parse_plan_args(args, p); rc >= 0) return rc;

  sp::Spec loaded;
  try {
    loaded = sp::load_spec(p.spec_path);
  } catch (const sp::SpecError& e) {
    std::cerr << "mvplan: error: " << e.what() << "\n";
    return 2;
  }
  auto request = plan_request(p);
  if (!request) return 2;
  std::optional<pl::PlanSetup> setup;
  try {
    setup.emplace(loaded, std::move(*request));
  } catch (const std::invalid_argument& e) {
    std::cerr << "mvplan: error: " << e.what() << "\n";
    return 2;
  }
  // Translated before the SIGINT handler is installed: Ctrl-C while translating ends mvplan.
  if (!setup_task(*setup, p)) return 2;
  const sp::Spec& spec = setup->spec();

  // Progress: a percentage line redrawn with \r, only on a terminal.
  const bool tty = !p.quiet && isatty(STDERR_FILENO);
  int last_percent = -1;
  bool last_solved = false;
  bool drew = false;
  pl::Progress progress;
  if (tty) {
    progress = [&](std::int64_t done, std::int64_t budget, bool solved) {
      const int percent = budget > 0 ? static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(budget)) : 0;
      if (percent == last_percent && solved == last_solved) return;
      last_percent = percent, last_solved = solved, drew = true;
      std::fprintf(stderr, "\rmvplan: planning %3d%% (%lld/%lld iterations)%s", percent, static_cast<long long>(done),
                   static_cast<long long>(budget), solved ? ", plan found" : "");
      std::fflush(stderr);
    };
  }

  // Ctrl-C stops the search; the planner adds the time limit itself.
  pl::Termination stop([] { return g_interrupted.load(std::memory_order_relaxed); });
  const auto previous = std::signal(SIGINT, on_sigint);
  pl::Plan plan;
  try {
    plan = setup->solve(stop, progress);
  } catch (const std::invalid_argument& e) {
    std::signal(SIGINT, previous);
    if (drew) std::fputs("\n", stderr);
    std::cerr << "mvplan: error: " << spec.source << ": " << e.what() << "\n";
    return 2;
  }
  std::signal(SIGINT, previous);
  if (drew) std::fputs("\n", stderr);

  const std::string text = pl::plan_to_json(plan, spec.workspace.dimension);
  if (p.out_path.empty() || p.out_path == "-") {
    std::cout << text << std::flush;
  } else if (const std::string err = write_atomically(p.out_path, text); !err.empty()) {
    std::cerr << "mvplan: error: " << p.out_path << ": " << err << "\n";
    return 2;
  }
  if (g_interrupted.load() && !p.quiet) std::cerr << "mvplan: interrupted; wrote the best plan found so far\n";
  const auto& cert = plan.certificate;
  if (!plan.found) {
    std::cerr << "mvplan: no plan found (" << plan.stats.iterations << " iterations, " << plan.stats.time_s << " s"
              << (cert.computed && !cert.lower_bound ? "; proven: no plan exists in this workspace"
                  : spec.planner.relax                ? ""
                                                      : "; --no-relax: the task may be infeasible")
              << ")\n";
    return 3;
  }
  if (!p.quiet) {
    std::ostringstream s;
    s.precision(4);
    s << "mvplan: plan found: violation " << plan.violation_total() << " (prefix " << plan.violation_prefix
      << ", suffix " << plan.violation_suffix << "), ";
    if (cert.lower_bound)
      s << (plan.minimal() ? "minimal" : "ABOVE") << " (lower bound " << *cert.lower_bound << "), ";
    else
      s << "not certified, ";
    s << "length " << plan.prefix_length << " + " << plan.suffix_length
      << ", " << plan.segments.size() << " segments, " << plan.stats.iterations << " iterations, " << plan.stats.time_s
      << " s";
    if (!p.out_path.empty() && p.out_path != "-") s << " -> " << p.out_path;
    std::cerr << s.str() << "\n";
  }
  if (cert.lower_bound && !plan.minimal()) {
    if (!p.quiet)
      std::cerr << "mvplan: warning: the plan's violation " << plan.violation_total() << " is above its lower bound "
                << *cert.lower_bound << ": not proven minimal (more --iterations may find a better plan)\n";
    return 4;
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
  // A file-size limit (ulimit -f) makes writes fail with EFBIG, reported, instead of killing.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    if (cmd == "ltl2nba") return cmd_ltl2nba(args);
    if (cmd == "plan") return cmd_plan(args);
  } catch (const std::bad_alloc&) {
    std::cerr << "mvplan: error: out of memory (std::bad_alloc) in 'mvplan " << cmd
              << "': the input is too large for the memory available (a smaller automaton or formula, fewer "
                 "--iterations, or more memory)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mvplan: error: " << e.what() << "\n";
    return 1;
  }
  return usage_error("unknown command '" + cmd + "'", kUsage);
}
