// The real-time loop: tick k is due at start + k/rate (absolute deadlines, so lateness never
// accumulates); the loop sleeps until the deadline, measures how late it woke, and runs the
// player's tick. A wake-up later than a whole period skips the ticks it missed (counted) rather
// than running them in a burst: show time follows the tick index, so the show stays on time.
//
// "Late" means woken at least a quarter of a period after the deadline; every wake-up's
// lateness also goes into histograms, and so does each tick's work time (wake-up to frames
// published). A target may ask for an instant that one of the coming
// ticks must fall on exactly (tick_target::align_to): the grid then moves by less than a period. Once per second of
// ticks the loop hands a status snapshot to a callback that must not block (keyrig play passes it to a printer thread).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>

#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_target.hpp"
#include "kr/hal/monotonic_clock.hpp"

namespace kr::player {

struct lateness_histogram {
    /// Upper bounds (µs, exclusive) of the buckets; the last bucket is everything above.
    static constexpr std::array<core::micros, 8> bounds = {50, 100, 250, 500, 1000, 2000, 5000, 10000};
    std::array<std::uint64_t, bounds.size() + 1> counts{};

    void add(core::micros lateness) noexcept {
        std::size_t i = 0;
        while (i < bounds.size() && lateness >= bounds[i]) {
            ++i;
        }
        ++counts[i];
    }
};

/// Microseconds in fine buckets, for percentiles: 1 µs wide below 100 µs, 10 µs below 1 ms,
/// 100 µs below 10 ms, 1 ms below 100 ms, then one bucket for the rest. A percentile is the
/// upper edge of the bucket it falls in — never below the truth, at most a bucket above — and
/// the maximum is kept exactly.
struct us_histogram {
    static constexpr std::size_t buckets = 100 + 90 + 90 + 90 + 1;
    std::array<std::uint32_t, buckets> counts{}; ///< saturate at 2^32 − 1 (49 days at 1 kHz)
    std::uint64_t total = 0;
    core::micros max = 0;

    /// The bucket of `us` (negative counts as 0).
    [[nodiscard]] static constexpr std::size_t bucket(core::micros us) noexcept {
        if (us < 100) {
            return us < 0 ? 0 : static_cast<std::size_t>(us);
        }
        if (us < 1000) {
            return 100 + static_cast<std::size_t>((us - 100) / 10);
        }
        if (us < 10'000) {
            return 190 + static_cast<std::size_t>((us - 1000) / 100);
        }
        if (us < 100'000) {
            return 280 + static_cast<std::size_t>((us - 10'000) / 1000);
        }
        return buckets - 1;
    }
    /// The first microsecond above bucket `b` (its exclusive upper edge).
    [[nodiscard]] static constexpr core::micros upper_edge(std::size_t b) noexcept {
        if (b < 100) {
            return static_cast<core::micros>(b) + 1;
        }
        if (b < 190) {
            return 100 + static_cast<core::micros>(b - 100 + 1) * 10;
        }
        if (b < 280) {
            return 1000 + static_cast<core::micros>(b - 190 + 1) * 100;
        }
        if (b < 370) {
            return 10'000 + static_cast<core::micros>(b - 280 + 1) * 1000;
        }
        return 0; // the last bucket has no edge: the maximum stands for it
    }
    void add(core::micros us) noexcept {
        std::uint32_t& c = counts[bucket(us)];
        c = c == UINT32_MAX ? c : c + 1;
        ++total;
        max = us > max ? us : max;
    }
    /// The `p`-th percentile (0 < p ≤ 100), µs: the upper edge of its bucket (the maximum when
    /// that is lower, or when it is the last bucket); 0 with nothing recorded.
    [[nodiscard]] core::micros percentile(double p) const noexcept {
        if (total == 0) {
            return 0;
        }
        // Nearest rank: the smallest value with at least p % of the samples at or below it.
        const auto rank = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(total)));
        std::uint64_t seen = 0;
        for (std::size_t b = 0; b < buckets; ++b) {
            seen += counts[b];
            if (seen >= rank && counts[b] > 0) {
                const core::micros edge = upper_edge(b) - 1; // the bucket's highest microsecond
                return b == buckets - 1 || edge > max ? max : edge;
            }
        }
        return max;
    }
    /// How many were `us` or more (exact when `us` is a bucket edge, e.g. 1000).
    [[nodiscard]] std::uint64_t at_least(core::micros us) const noexcept {
        std::uint64_t n = 0;
        for (std::size_t b = bucket(us); b < buckets; ++b) {
            n += counts[b];
        }
        return n;
    }
};

struct loop_stats {
    std::uint64_t ticks = 0;  ///< ticks run
    std::uint64_t late = 0;   ///< ticks woken ≥ period/4 after their deadline
    std::uint64_t missed = 0; ///< ticks skipped because the loop woke after their deadline had passed
    core::micros max_lateness = 0;
    lateness_histogram histogram;
    /// Each wake-up's lateness against the deadline it slept for, finely (for percentiles).
    us_histogram lateness;
    /// Each tick's own work: from its wake-up until the player's tick returned (its frames
    /// published) — what the tick costs, apart from when the scheduler ran it.
    us_histogram work;
};

/// The tick the loop puts on instant `at` when asked after tick `k` (due at `here`) to align
/// to it: the nearest grid point that keeps the next tick at least half a period after this
/// one (at or before k for an instant already past: the grid then runs through it).
[[nodiscard]] std::int64_t aligned_tick(std::int64_t k, core::micros here, core::micros at,
                                        core::micros period) noexcept;

class tick_loop {
public:
    tick_loop(hal::monotonic_clock& clock, tick_target& p, int rate_hz) noexcept;

    /// Called once per second of ticks (and at the end) from the loop's thread; must not block.
    using status_callback = std::function<void(const loop_stats&)>;

    /// Runs until the player has finished. When `stop` becomes true, or after `duration` µs
    /// (0: no limit), the player is asked to stop (it ramps to its safe pose first).
    void run(const std::atomic<bool>& stop, core::micros duration, const status_callback& on_second);

    /// Called after every tick with its number and nominal time (for traces in keyrig sim; it
    /// runs inside the loop, so keyrig play leaves it unset).
    void set_after_tick(std::function<void(std::int64_t, core::micros)> f) { m_after_tick = std::move(f); }

    [[nodiscard]] const loop_stats& stats() const noexcept { return m_stats; }
    /// When the loop last woke (its clock, µs): the actual start of the tick running or just run.
    [[nodiscard]] core::micros last_wake() const noexcept { return m_last_wake; }
    [[nodiscard]] core::micros period() const noexcept { return core::tick_time(1, m_rate_hz); }

private:
    [[nodiscard]] core::micros offset(std::int64_t k) const noexcept { return core::tick_time(k, m_rate_hz); }

    hal::monotonic_clock& m_clock;
    tick_target& m_player;
    std::int64_t m_rate_hz;
    loop_stats m_stats;
    core::micros m_last_wake = 0;
    std::function<void(std::int64_t, core::micros)> m_after_tick;
};

} // namespace kr::player
