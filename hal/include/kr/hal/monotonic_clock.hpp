// A monotonic clock with absolute-deadline sleep, the time base of the player's tick.
// Times are core::micros (µs) since an arbitrary epoch fixed when the clock is made.
#pragma once

#include "kr/core/time.hpp"
#include "kr/hal/status.hpp"

namespace kr::hal {

class monotonic_clock {
public:
    virtual ~monotonic_clock() = default;

    /// The current time. Never goes backwards. Does not block.
    [[nodiscard]] core::micros now() const noexcept { return do_now(); }

    /// Blocks until `deadline` (absolute; returns at once if it has passed). Deadlines, not
    /// durations, so that lateness never accumulates from tick to tick.
    [[nodiscard]] status sleep_until(core::micros deadline) noexcept { return do_sleep_until(deadline); }

private:
    virtual core::micros do_now() const noexcept = 0;
    virtual status do_sleep_until(core::micros deadline) noexcept = 0;
};

} // namespace kr::hal
