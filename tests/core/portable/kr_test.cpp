#include "kr_test.hpp"

namespace kr::test {
namespace {
test_case* g_first = nullptr;
test_case* g_last = nullptr;
int g_failures_in_case = 0;
} // namespace

registrar::registrar(const char* name, void (*body)()) noexcept : entry{name, body, nullptr} {
    // Keep registration order (= source order within a file) for readable output.
    if (g_last == nullptr) {
        g_first = &entry;
    } else {
        g_last->next = &entry;
    }
    g_last = &entry;
}

void write_integer(std::int64_t v) {
    char buf[24];
    int n = 0;
    std::uint64_t u = v < 0 ? 0 - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
    do {
        buf[n++] = static_cast<char>('0' + u % 10);
        u /= 10;
    } while (u != 0);
    char out[26];
    int m = 0;
    if (v < 0) {
        out[m++] = '-';
    }
    while (n > 0) {
        out[m++] = buf[--n];
    }
    out[m] = '\0';
    write_text(out);
}

void write_number(double v) {
    // Enough for diagnostics: sign, integer part, 9 decimals (no printf: it pulls in the heap).
    if (!(v == v)) {
        write_text("nan");
        return;
    }
    if (v < 0) {
        write_text("-");
        v = -v;
    }
    if (v > 9.0e18) {
        write_text("huge");
        return;
    }
    auto whole = static_cast<std::int64_t>(v);
    double frac = v - static_cast<double>(whole);
    auto decimals = static_cast<std::int64_t>(frac * 1e9 + 0.5);
    if (decimals >= 1000000000) {
        ++whole;
        decimals -= 1000000000;
    }
    write_integer(whole);
    write_text(".");
    char digits[10];
    for (int i = 8; i >= 0; --i) {
        digits[i] = static_cast<char>('0' + decimals % 10);
        decimals /= 10;
    }
    digits[9] = '\0';
    write_text(digits);
}

void report_failure(const char* file, int line, const char* what) {
    ++g_failures_in_case;
    write_text("  FAILED ");
    write_text(file);
    write_text(":");
    write_integer(line);
    write_text(": ");
    write_text(what);
    write_text("\n");
}

void report_failure_near(const char* file, int line, const char* what, double a, double b, double tol) {
    report_failure(file, line, what);
    write_text("    values ");
    write_number(a);
    write_text(" and ");
    write_number(b);
    write_text(", tolerance ");
    write_number(tol);
    write_text("\n");
}

int run_all() {
    int failed = 0;
    int passed = 0;
    for (test_case* t = g_first; t != nullptr; t = t->next) {
        g_failures_in_case = 0;
        t->body();
        write_text(g_failures_in_case == 0 ? "[ OK ] " : "[FAIL] ");
        write_text(t->name);
        write_text("\n");
        if (g_failures_in_case == 0) {
            ++passed;
        } else {
            ++failed;
        }
    }
    write_integer(passed);
    write_text(" passed, ");
    write_integer(failed);
    write_text(" failed\n");
    return failed;
}

} // namespace kr::test
