// The real-time loop: tick k is due at start + k/rate (absolute deadlines, so lateness never
// accumulates); the loop sleeps until the deadline, measures how late it woke, and runs the
// player's tick. A wake-up later than a whole period skips the ticks it missed (counted) rather
// than running them in a burst: show time follows the tick index, so the show stays on time.
//
// "Late" means woken at least a quarter of a period after the deadline; every wake-up's
// lateness also goes into a histogram. A target may ask for an instant that one of the coming
// ticks must fall on exactly (tick_target::align_to): the grid then moves by less than a period. Once per second of
// ticks the loop hands a status snapshot to a callback that must not block (keyrig play passes it to a printer thread).
#pragma once

#include <array>
#include <atomic>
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

struct loop_stats {
    std::uint64_t ticks = 0;  ///< ticks run
    std::uint64_t late = 0;   ///< ticks woken ≥ period/4 after their deadline
    std::uint64_t missed = 0; ///< ticks skipped because the loop woke after their deadline had passed
    core::micros max_lateness = 0;
    lateness_histogram histogram;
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
