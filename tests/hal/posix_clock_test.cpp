// The Linux clock: monotonic, and sleep_until returns at (not before) an absolute deadline.
#include <gtest/gtest.h>

#include <ctime>

#include "kr/hal/posix/posix_clock.hpp"

namespace {
using kr::hal::posix::posix_clock;

TEST(PosixClock, MatchesClockMonotonic) {
    posix_clock c;
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const auto system = static_cast<kr::core::micros>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
    EXPECT_NEAR(static_cast<double>(static_cast<const kr::hal::monotonic_clock&>(c).now()), static_cast<double>(system),
                1e5);
}

TEST(PosixClock, SleepUntilAnAbsoluteDeadline) {
    posix_clock c;
    kr::hal::monotonic_clock& clock = c;
    const auto start = clock.now();
    kr::core::micros previous = start;
    // Ten 5 ms ticks on absolute deadlines: never early, never going backwards.
    for (int tick = 1; tick <= 10; ++tick) {
        const auto deadline = start + tick * 5'000;
        ASSERT_EQ(clock.sleep_until(deadline), kr::hal::status::ok);
        const auto now = clock.now();
        EXPECT_GE(now, deadline);
        EXPECT_GE(now, previous);
        previous = now;
    }
    // A deadline in the past returns at once.
    EXPECT_EQ(clock.sleep_until(start), kr::hal::status::ok);
}

} // namespace
