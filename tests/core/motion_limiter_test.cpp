// The safety envelope: limits hold, the output never passes its target, step responses match
// the time-optimal (bang-bang) arrival time worked out analytically, moving targets are tracked
// without lag, and it rests exactly at 1 kHz.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "kr/core/motion/motion_limiter.hpp"
#include "kr/core/number/fixed.hpp"
#include "support/test_rng.hpp"

namespace {
using namespace kr::core;

motion_limits<double> servo_limits() { return {-90, 90, 300, 2000}; } // 300 °/s, 2000 °/s²

// The least time to move D from rest to rest with speed ≤ v and acceleration ≤ a.
double bang_bang_time(double d, double v, double a) { return d >= v * v / a ? d / v + v / a : 2 * std::sqrt(d / a); }

void step_response(double rate_hz, double distance) {
    motion_limiter<double> m(servo_limits(), 0);
    const double dt = 1 / rate_hz;
    double x_prev = 0;
    int ticks = 0;
    while (m.position() != distance && ticks < 100000) {
        const double v_prev = m.velocity();
        const double x = m.step(distance, dt);
        ++ticks;
        ASSERT_LE(x, distance) << "overshoot at tick " << ticks;
        ASSERT_GE(x, x_prev) << "moved backwards";
        ASSERT_LE(std::abs(m.velocity()), 300 + 1e-9);
        ASSERT_LE(std::abs(m.velocity() - v_prev), 2000 * dt + 1e-9) << "tick " << ticks;
        x_prev = x;
    }
    const double expected = bang_bang_time(distance, 300, 2000);
    EXPECT_NEAR(ticks * dt, expected, 2.5 * dt + 0.02 * expected) << rate_hz << " Hz, " << distance;
    EXPECT_EQ(m.counters().forced_stop, 0u); // a still target is always braked for in time
    // And it rests there exactly.
    for (int i = 0; i < 1000; ++i) {
        const double v_prev = m.velocity();
        ASSERT_EQ(m.step(distance, dt), distance);
        ASSERT_LE(std::abs(m.velocity() - v_prev), 2000 * dt + 1e-9);
    }
    EXPECT_EQ(m.velocity(), 0.0);
}

TEST(MotionLimiter, StepResponseMatchesBangBangAt100Hz) {
    step_response(100, 80); // reaches full speed
    step_response(100, 10); // triangular profile
}
TEST(MotionLimiter, StepResponseMatchesBangBangAt1kHz) {
    step_response(1000, 80);
    step_response(1000, 10);
    step_response(1000, 0.01);
}

TEST(MotionLimiter, ClampCounts) {
    motion_limiter<double> m(servo_limits(), 0);
    for (int i = 0; i < 200; ++i) {
        m.step(120, 0.01);
    }
    EXPECT_EQ(m.position(), 90.0);
    EXPECT_EQ(m.counters().clamped, 200u);
    EXPECT_GT(m.counters().speed, 0u);
    EXPECT_GT(m.counters().acceleration, 0u);
}

TEST(MotionLimiter, TracksAMovingTargetWithoutLag) {
    motion_limiter<double> m(servo_limits(), 0);
    const double dt = 0.001, u = 50; // 50 °/s, well inside the limits
    int on_target = 0;
    for (int i = 1; i <= 3000; ++i) {
        const double target = -60 + u * i * dt;
        m.step(target, dt);
        if (i > 1000) {
            on_target += m.position() == target ? 1 : 0;
        }
    }
    EXPECT_EQ(on_target, 2000); // caught up within a second, then exactly on it
    EXPECT_NEAR(m.velocity(), u, 1e-6);
}

// A show within the limits — a sine of 60° at 0.5 Hz (188 °/s, 592 °/s² peak) — joined from
// rest: the catch-up must end without a forced stop (the braking leaves room for the target's
// own deceleration), and from then on the output is exactly on the curve.
void catch_up_onto_a_sine(double rate_hz) {
    motion_limiter<double> m(servo_limits(), 0);
    const double dt = 1 / rate_hz;
    const double pi = 3.14159265358979323846;
    double v_prev = 0;
    int on_curve_late = 0, late_ticks = 0;
    for (int i = 1; i <= static_cast<int>(6 * rate_hz); ++i) {
        const double t = i * dt;
        const double target = 60 * std::sin(pi * t + 1.0); // starts away from 0, moving
        m.step(target, dt);
        ASSERT_LE(std::abs(m.velocity() - v_prev), 2000 * dt + 1e-9) << rate_hz << " Hz, tick " << i;
        v_prev = m.velocity();
        if (t > 2) {
            ++late_ticks;
            on_curve_late += std::abs(m.position() - target) < 1e-6 ? 1 : 0;
        }
    }
    EXPECT_EQ(m.counters().forced_stop, 0u) << rate_hz << " Hz";
    EXPECT_EQ(on_curve_late, late_ticks) << rate_hz << " Hz";
}

TEST(MotionLimiter, CatchesUpWithADeceleratingTargetWithinTheLimits) {
    catch_up_onto_a_sine(1000);
    catch_up_onto_a_sine(100);
    catch_up_onto_a_sine(50);
}

TEST(MotionLimiter, NeverPassesTheTargetOnRandomShows) {
    kr::test::test_rng rng(5);
    motion_limiter<double> m(servo_limits(), 0);
    const double dt = 0.001;
    double target = 0;
    std::uint32_t forced = 0;
    for (int i = 0; i < 200000; ++i) {
        if (i % 150 == 0) {
            target = rng.uniform(-100, 100); // jumps, some outside the clamp
        }
        const double r = std::clamp(target, -90.0, 90.0);
        const double before = r - m.position();
        const double v_prev = m.velocity();
        m.step(target, dt);
        const double after = r - m.position();
        ASSERT_TRUE(after == 0 || (after > 0) == (before > 0)) << "passed the target at tick " << i;
        ASSERT_LE(std::abs(m.velocity()), 300 + 1e-9);
        // The acceleration limit holds except on a counted forced stop (a target that jumped
        // closer than the output could brake for).
        if (m.counters().forced_stop == forced) {
            ASSERT_LE(std::abs(m.velocity() - v_prev), 2000 * dt + 1e-6) << "tick " << i;
        }
        forced = m.counters().forced_stop;
    }
    EXPECT_LT(m.counters().forced_stop, 200000u / 150); // at most one per target jump
}

TEST(MotionLimiter, FixedPointReachesItsTargetExactly) {
    motion_limits<q16_16> l{q16_16(-90), q16_16(90), q16_16(300), q16_16(2000)};
    motion_limiter<q16_16> m(l, q16_16(0));
    const q16_16 dt = q16_16::from_double(0.01);
    const q16_16 target = q16_16::from_double(37.5);
    int ticks = 0;
    while (m.position() != target && ticks < 1000) {
        ASSERT_LE(m.step(target, dt), target);
        ++ticks;
    }
    EXPECT_LT(ticks, 1000);
    EXPECT_NEAR(ticks * 0.01, bang_bang_time(37.5, 300, 2000), 0.05);
}

} // namespace

// The look-ahead skips its braking speed where braking from v surely stops short of the bound
// (stops_within). That shortcut may never say so where braking_speed is below v: checked at and
// around braking_speed's own answer (where the bound it uses is tight, v/b near k + 1/2) and
// against the discrete braking simulated exactly in long double. And it must say so for most
// speeds well below it, or it saves nothing.
TEST(MotionLimiter, TheLookaheadShortcutNeverSkipsABrakingThatBinds) {
    using fx = q16_16;
    using lim = motion_limiter<fx>;
    kr::test::test_rng rng(0x5109);
    long taken = 0, checked = 0, slow_cases = 0, slow_taken = 0;
    for (int i = 0; i < 200000; ++i) {
        const double rate = i % 3 == 0 ? 1000 : (i % 3 == 1 ? 100 : rng.uniform(20, 2000));
        const fx dt = from_double<fx>(1 / rate);
        const fx a = from_double<fx>(std::exp(rng.uniform(std::log(1.0), std::log(50000.0))));
        const fx adt = a * dt;
        const fx d =
            fx::from_raw(1 + static_cast<std::int32_t>(rng.next_u64() % (i % 2 == 0 ? 65536u * 4 : 65536u * 400)));
        const fx c = lim::braking_speed(d, adt, dt);
        // Just around braking_speed's answer: the shortcut must not claim a speed above it.
        for (int k = -6; k <= 6; ++k) {
            const fx v = fx::from_raw(c.raw() + k);
            if (v.raw() <= 0) {
                continue;
            }
            ++checked;
            if (lim::stops_within(v, d, adt, dt)) {
                ++taken;
                ASSERT_LE(v.raw(), c.raw()) << "d " << d.raw() << " adt " << adt.raw() << " dt " << dt.raw();
                // And braking from v at b (the 63/64 braking_speed plans for) really stops within d.
                const long double b = static_cast<long double>(adt.raw() - (adt.raw() >> 6)) / 65536;
                long double w = static_cast<long double>(v.raw()) / 65536, covered = 0;
                while (w > 0) {
                    covered += w * (static_cast<long double>(dt.raw()) / 65536);
                    w -= b;
                }
                ASSERT_LE(covered, static_cast<long double>(d.raw()) / 65536 * (1 + 1e-12L));
            }
        }
        // Well below it (under 90 %), and the bound is then usually far: the shortcut is taken.
        const fx slow = fx::from_raw(static_cast<std::int32_t>(c.raw() * rng.uniform(0.0, 0.9)));
        if (slow.raw() > 0 && c.raw() > 1000) {
            ++slow_cases;
            slow_taken += lim::stops_within(slow, d, adt, dt) ? 1 : 0;
        }
    }
    std::printf("  %ld speeds within 6 steps of braking_speed, %ld taken (all at or below it); "
                "%ld of %ld speeds under 90 %% of it taken\n",
                checked, taken, slow_taken, slow_cases);
    EXPECT_GT(checked, 1000000);
    EXPECT_GT(taken, 0);
    EXPECT_GT(slow_taken, slow_cases * 9 / 10); // it saves the braking speed on most ticks
}

// The envelope skips braking_speed (and the prepared division by dt) when the output is exactly
// on the target's path, taking 0 for the closing speed: that holds only because braking_speed
// gives 0 for no distance, at every a·dt and dt, in both number types.
TEST(MotionLimiter, NoDistanceNeedsNoClosingSpeed) {
    using fx = q16_16;
    kr::test::test_rng rng(0x2512);
    for (int i = 0; i < 20000; ++i) {
        const double rate = rng.uniform(20, 4000);
        const double adt = i % 10 == 0 ? 0.0 : std::exp(rng.uniform(std::log(1e-4), std::log(2000.0)));
        ASSERT_EQ(motion_limiter<fx>::braking_speed(fx(0), from_double<fx>(adt), from_double<fx>(1 / rate)).raw(), 0)
            << "adt " << adt << " rate " << rate;
        if (adt > 0) {
            const double v = motion_limiter<double>::braking_speed(0.0, adt, 1 / rate);
            ASSERT_EQ(v, 0.0) << "adt " << adt << " rate " << rate;
            ASSERT_FALSE(std::signbit(v));
        }
    }
}
