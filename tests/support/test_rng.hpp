// A fixed-seed random source shared by every test (host and target), so a failure reproduces
// from the seed alone. splitmix64: tiny, allocation-free, the same sequence on every platform.
#pragma once

#include <cstdint>

namespace kr::test {

class test_rng {
public:
    explicit constexpr test_rng(std::uint64_t seed) noexcept : m_state(seed) {}

    constexpr std::uint64_t next_u64() noexcept {
        std::uint64_t z = (m_state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }

    constexpr std::int32_t next_i32() noexcept { return static_cast<std::int32_t>(next_u64() >> 32); }

    /// Uniform in [lo, hi).
    constexpr double uniform(double lo, double hi) noexcept {
        const double unit = static_cast<double>(next_u64() >> 11) * (1.0 / 9007199254740992.0);
        return lo + (hi - lo) * unit;
    }

    /// Uniform in 0 … n − 1 (n > 0).
    constexpr int below(int n) noexcept { return static_cast<int>((next_u64() >> 33) % static_cast<std::uint64_t>(n)); }

private:
    std::uint64_t m_state;
};

} // namespace kr::test
