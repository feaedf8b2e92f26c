#pragma once
// The translation budget's clock and stop request, polled from loops outside translate.cpp.
//
// A translation (translate.cpp's Budget) registers itself for its thread while it runs; a long
// loop elsewhere in the automata module (Guard::normalize on guards of thousands of cubes, the
// reductions) calls poll_translation_budget(), which checks the active translation's
// time_limit and stop request and throws TranslationLimit when either is due. With no
// translation running (the planner's guards) it returns at once.

namespace mvltl::automata::detail {

/// Throws TranslationLimit ("time_limit" or "interrupted") when the translation running on this
/// thread is past its time limit or asked to stop; `stage` names where, for the message.
void poll_translation_budget(const char* stage);

}  // namespace mvltl::automata::detail
