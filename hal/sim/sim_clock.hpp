// The simulated clock: virtual time that moves only when told. sleep_until() jumps straight to
// the deadline, so a ten-minute show runs in as long as its computation takes, and every run
// with the same inputs produces the same times.
#pragma once

#include "kr/hal/monotonic_clock.hpp"

namespace kr::hal::sim {

class sim_clock final : public monotonic_clock {
public:
    explicit sim_clock(core::micros start = 0) noexcept : m_now(start) {}

    /// Moves time forward by dt ≥ 0 (negative values are ignored: time never goes back).
    void advance(core::micros dt) noexcept { m_now += dt > 0 ? dt : 0; }
    /// Moves time to t if t is later than now.
    void advance_to(core::micros t) noexcept { m_now = t > m_now ? t : m_now; }

private:
    core::micros do_now() const noexcept override { return m_now; }
    status do_sleep_until(core::micros deadline) noexcept override {
        advance_to(deadline);
        return status::ok;
    }

    core::micros m_now;
};

} // namespace kr::hal::sim
