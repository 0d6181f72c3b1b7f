// Counts every heap allocation of the test program that includes this header: operator new
// (all forms) and malloc (link the program with -Wl,--wrap=malloc). Include it in exactly one
// source file of the program; read kr::test::allocations() before and after the code under test.
#pragma once

#include <cstdlib>
#include <new>

namespace kr::test {
// volatile: otherwise GCC may move the read of the counter past the calls being counted.
inline volatile long g_allocations = 0;
inline long allocations() { return g_allocations; }
} // namespace kr::test

void* operator new(std::size_t n) {
    kr::test::g_allocations = kr::test::g_allocations + 1;
    if (void* p = std::malloc(n ? n : 1)) {
        return p;
    }
    std::abort();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
extern "C" {
void* __real_malloc(std::size_t);
void* __wrap_malloc(std::size_t n) {
    kr::test::g_allocations = kr::test::g_allocations + 1;
    return __real_malloc(n);
}
}
