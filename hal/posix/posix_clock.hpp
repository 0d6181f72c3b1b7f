// The real clock on Linux: CLOCK_MONOTONIC, and sleeps to an absolute deadline with
// clock_nanosleep(TIMER_ABSTIME), so a late wake-up never shifts the next tick.
#pragma once

#include "kr/hal/monotonic_clock.hpp"

namespace kr::hal::posix {

class posix_clock final : public monotonic_clock {
private:
    core::micros do_now() const noexcept override;
    /// Retries after a signal (EINTR) until the deadline has passed.
    status do_sleep_until(core::micros deadline) noexcept override;
};

} // namespace kr::hal::posix
