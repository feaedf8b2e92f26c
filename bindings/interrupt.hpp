#pragma once
// Ctrl-C during long C++ calls made with the GIL released: a poll the C++ side calls often
// (TranslateOptions::stop), which at most every kPeriod takes the GIL and asks Python for
// pending signals, and `asked()` when given (a Python callback's stop request: mvltl plan's
// SIGINT handler only sets a flag, which the progress callback reports). A raised exception,
// or KeyboardInterrupt when asked, is kept and the poll answers true from then on, so the C++
// call stops; rethrow() raises it once the GIL is held again.
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <utility>

namespace mvltl_bindings {

class Interrupt {
 public:
  static constexpr auto kPeriod = std::chrono::milliseconds(100);

  Interrupt() = default;
  /// `asked` runs with the GIL; true stops the call as a KeyboardInterrupt would.
  explicit Interrupt(std::function<bool()> asked) : asked_(std::move(asked)) {}

  /// True once a signal handler raised (call without the GIL).
  bool operator()() {
    if (raised_.load(std::memory_order_relaxed)) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < kPeriod) return false;
    last_ = now;
    pybind11::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
      if (asked_ && asked_()) {
        PyErr_SetNone(PyExc_KeyboardInterrupt);
        throw pybind11::error_already_set();
      }
    } catch (...) {    // the signal handler's exception, or the callback's own
      error_ = std::current_exception();
      raised_.store(true);
    }
    return raised_.load();
  }
  bool raised() const { return raised_.load(); }
  /// Raise the kept exception, if any (with the GIL held).
  void rethrow() {
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 private:
  std::atomic<bool> raised_{false};
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::exception_ptr error_;
  std::function<bool()> asked_;
};

}  // namespace mvltl_bindings
