#include "kr/firmware/player/tick_loop.hpp"

#include <cmath>

namespace kr::player {

tick_loop::tick_loop(hal::monotonic_clock& clock, tick_target& p, int rate_hz) noexcept
    : m_clock(clock), m_player(p), m_rate_hz(rate_hz > 0 ? rate_hz : core::default_rate_hz) {}

std::int64_t aligned_tick(std::int64_t k, core::micros here, core::micros at, core::micros period) noexcept {
    const auto p = static_cast<double>(period);
    const auto m = static_cast<std::int64_t>(std::ceil(static_cast<double>(here - at) / p + 0.5));
    return k + 1 - m;
}

void tick_loop::run(const std::atomic<bool>& stop, core::micros duration, const status_callback& on_second) {
    // The first tick one period from now: time to settle (page faults, caches) before deadlines count.
    core::micros start = m_clock.now() + period();
    const core::micros late_after = period() / 4;
    bool stop_asked = false;
    std::int64_t next_report = m_rate_hz;
    for (std::int64_t k = 0; !m_player.finished(); ++k) {
        const core::micros deadline = start + offset(k);
        (void)m_clock.sleep_until(deadline);
        const core::micros woke = m_clock.now();
        m_last_wake = woke;
        // Against the deadline actually missed (this one), also when later ones passed too: the
        // worst case is never hidden behind the tick that runs instead.
        const core::micros lateness = woke - deadline;
        // Woken after later deadlines passed: those ticks are gone; run the newest one.
        std::int64_t skip = 0;
        while (woke >= start + offset(k + skip + 1)) {
            ++skip;
        }
        if (skip > 0) {
            k += skip;
            m_stats.missed += static_cast<std::uint64_t>(skip);
        }
        m_stats.histogram.add(lateness);
        m_stats.lateness.add(lateness);
        m_stats.max_lateness = lateness > m_stats.max_lateness ? lateness : m_stats.max_lateness;
        if (lateness >= late_after) {
            ++m_stats.late;
        }
        if (!stop_asked && (stop.load(std::memory_order_relaxed) || (duration > 0 && offset(k) >= duration))) {
            m_player.request_stop();
            stop_asked = true;
        }
        m_player.tick(k, start + offset(k));
        m_stats.work.add(m_clock.now() - woke);
        ++m_stats.ticks;
        if (m_after_tick) {
            m_after_tick(k, start + offset(k));
        }
        if (const core::micros at = m_player.align_to(); at > 0) {
            // The grid moves by less than a period so that one of its deadlines is `at` exactly;
            // the next tick stays at least half a period after this one. Later deadlines stay
            // absolute (on the new grid): nothing accumulates.
            start = at - offset(aligned_tick(k, start + offset(k), at, period()));
        }
        if (k >= next_report) {
            next_report = k + m_rate_hz;
            if (on_second) {
                on_second(m_stats);
            }
        }
    }
    if (on_second) {
        on_second(m_stats);
    }
}

} // namespace kr::player
