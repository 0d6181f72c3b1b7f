// Show time inside the core: signed 64-bit microseconds.
//
// Integer time keeps key times and tick times exact (a 100 Hz tick is exactly 10000 µs; 0.1 s
// is not representable in binary floating or fixed point), makes the cursor's comparisons exact,
// and covers ±292 000 years. Show files give seconds; loaders round them to the nearest µs.
#pragma once

#include <cstdint>

namespace kr::core {

using micros = std::int64_t;

/// Seconds (double, as in show files) to the nearest microsecond. Callers validate the range
/// first (|s| < 9.2e12); this is only the rounding rule: nearest, ties away from zero.
[[nodiscard]] constexpr micros micros_from_seconds(double seconds) noexcept {
    const double us = seconds * 1e6;
    return static_cast<micros>(us >= 0 ? us + 0.5 : us - 0.5);
}

[[nodiscard]] constexpr double seconds_from_micros(micros t) noexcept { return static_cast<double>(t) * 1e-6; }

/// The tick rate when a rig gives none.
inline constexpr int default_rate_hz = 100;

/// When tick `k` falls, µs after tick 0, at `rate_hz` ticks a second: k·10⁶/rate in integers, so
/// 300 Hz does not drift by 1/3 µs a tick and no tick time is ever a running sum.
[[nodiscard]] constexpr micros tick_time(std::int64_t k, std::int64_t rate_hz) noexcept {
    return k * 1'000'000 / rate_hz;
}

} // namespace kr::core
