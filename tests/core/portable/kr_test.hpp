// A dependency-free test runner for the core, for targets where GoogleTest does not fit
// (Cortex-M under qemu-system-arm with semihosting) and for ARM Linux under qemu-user.
//
// KR_TEST(name) registers a case through a static object (the bare-metal start-up code runs
// the init_array); KR_CHECK* record failures and carry on. run_all() returns the number of
// failed cases, which the platform's main turns into the process exit status.
// Output goes through write_text(), which each platform provides (stdout or semihosting).
#pragma once

#include <cstdint>

namespace kr::test {

/// Provided by the platform: write a NUL-terminated string.
void write_text(const char* text);

struct test_case {
    const char* name;
    void (*body)();
    test_case* next;
};

struct registrar {
    registrar(const char* name, void (*body)()) noexcept;
    test_case entry;
};

void report_failure(const char* file, int line, const char* what);
void report_failure_near(const char* file, int line, const char* what, double a, double b, double tol);
void write_number(double v);
void write_integer(std::int64_t v);

/// Runs every registered case; returns how many failed.
int run_all();

} // namespace kr::test

#define KR_TEST(name)                                                                                                  \
    static void kr_test_body_##name();                                                                                 \
    static ::kr::test::registrar kr_test_reg_##name{#name, kr_test_body_##name};                                       \
    static void kr_test_body_##name()

#define KR_CHECK(cond) ((cond) ? static_cast<void>(0) : ::kr::test::report_failure(__FILE__, __LINE__, #cond))

#define KR_CHECK_NEAR(a, b, tol)                                                                                       \
    do {                                                                                                               \
        const double kr_a_ = static_cast<double>(a);                                                                   \
        const double kr_b_ = static_cast<double>(b);                                                                   \
        const double kr_d_ = kr_a_ > kr_b_ ? kr_a_ - kr_b_ : kr_b_ - kr_a_;                                            \
        if (!(kr_d_ <= static_cast<double>(tol))) {                                                                    \
            ::kr::test::report_failure_near(__FILE__, __LINE__, #a " ~ " #b, kr_a_, kr_b_, static_cast<double>(tol));  \
        }                                                                                                              \
    } while (0)
