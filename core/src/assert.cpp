#include "kr/core/assert.hpp"

namespace kr::core {
namespace {
assert_handler g_handler = nullptr;
} // namespace

void set_assert_handler(assert_handler handler) noexcept { g_handler = handler; }

void assert_failed(const char* expression, const char* file, int line) noexcept {
    if (g_handler != nullptr) {
        g_handler(expression, file, line);
    }
    // A handler must not return; if it does, or none is installed, stop here.
    __builtin_trap();
}

} // namespace kr::core
