// One replaceable handler for programming errors (a broken precondition, never bad user input:
// user input is validated at the boundary and reported as a status).
//
// The default handler traps. A host program or test may install its own (to print, to log, or
// to record the failure in a test); it must not return.
#pragma once

namespace kr::core {

using assert_handler = void (*)(const char* expression, const char* file, int line);

/// Installs `handler` (nullptr restores the default trap). Not thread-safe: call at start-up.
void set_assert_handler(assert_handler handler) noexcept;

/// Calls the installed handler; never returns.
[[noreturn]] void assert_failed(const char* expression, const char* file, int line) noexcept;

} // namespace kr::core

#define KR_ASSERT(expr) ((expr) ? static_cast<void>(0) : ::kr::core::assert_failed(#expr, __FILE__, __LINE__))
