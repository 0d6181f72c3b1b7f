#include "kr/hal/posix/posix_clock.hpp"

#include <cerrno>
#include <ctime>

namespace kr::hal::posix {

core::micros posix_clock::do_now() const noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<core::micros>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

status posix_clock::do_sleep_until(core::micros deadline) noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadline / 1'000'000);
    ts.tv_nsec = static_cast<long>((deadline % 1'000'000) * 1000);
    for (;;) {
        const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        if (rc == 0) {
            return status::ok;
        }
        if (rc != EINTR) {
            return status::io_error;
        }
    }
}

} // namespace kr::hal::posix
