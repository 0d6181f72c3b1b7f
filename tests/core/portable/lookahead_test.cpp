// The safety envelope with its look-ahead (motion_limiter::step with floor and ceiling from a
// lookahead_ring), as a property over random target sequences and limits — speed only,
// acceleration only, both, neither; 50 to 1000 ticks a second — in double and Q16.16, on the
// host and on every cross target. Tick by tick, from the definitions (not from the limiter):
//
//   - the position stays within the limits;
//   - the speed |x_k − x_{k−1}|/dt stays within max_speed, and its change within
//     max_acceleration·dt;
//   - no overshoot: a step up never ends above the highest target within the horizon before or
//     after (ticks k − N … k + N, N the look-ahead), a step down never below the lowest;
//
// each to the rounding of the number type (double: 1e-9; Q16.16: a few of its 2^−16 steps per
// tick). Plus the named regression of issue 16: a jaw rising 0 → 30° in 0.3 s and holding, with
// only max_acceleration 500, peaks at the show's 30.05°, not 45°.
#include "kr/core/motion/lookahead_ring.hpp"
#include "kr/core/motion/motion_limiter.hpp"
#include "kr_test.hpp"
#include "support/test_rng.hpp"

namespace {
using namespace kr::core;

#if defined(__arm__) && !defined(__linux__)
constexpr int cases_per_type = 60; // a Cortex-M under qemu (16 KB of RAM on the micro:bit)
constexpr int max_ticks = 300;
constexpr int max_horizon = 40;
#elif defined(__arm__) || defined(__aarch64__)
constexpr int cases_per_type = 150; // ARM Linux under qemu-user: emulated, many times slower
constexpr int max_ticks = 1500;
constexpr int max_horizon = 400;
#else
constexpr int cases_per_type = 1000;
constexpr int max_ticks = 1500;
constexpr int max_horizon = 400;
#endif

using rng = kr::test::test_rng;

/// A show-like target, one tick at a time: holds, jumps, ramps and smooth moves between random
/// values, each lasting a random number of ticks.
struct target_source {
    rng& r;
    int rate;
    double value = 0, from = 0, to = 0;
    int kind = 0, left = 0, length = 1;
    double next() {
        if (left == 0) {
            kind = r.below(4);
            length = left = 1 + r.below(rate); // up to a second
            from = value;
            to = r.uniform(-120, 120);
            if (kind == 0) {
                to = from; // hold
            }
        }
        --left;
        const double s = 1.0 - static_cast<double>(left) / length;
        switch (kind) {
        case 1: value = to; break;                                       // jump (step keys)
        case 2: value = from + (to - from) * s; break;                   // ramp (linear keys)
        case 3: value = from + (to - from) * s * s * (3 - 2 * s); break; // smooth (eased)
        default: break;
        }
        return value;
    }
};

template <typename T>
struct slack_of {
    static constexpr double position = 1e-9, per_tick = 1e-9;
};
template <>
struct slack_of<q16_16> {
    static constexpr double position = 64.0 / 65536, per_tick = 16.0 / 65536;
};

struct case_stats {
    int cases = 0, ticks = 0, failures = 0;
};

template <typename T>
void run_case(rng& r, int mode, case_stats& stats) {
    static const int rates[] = {50, 100, 250, 500, 1000};
    const int rate = rates[r.below(5)];
    const double dt_d = 1.0 / rate;
    const bool speed = mode == 0 || mode == 2, accel = mode == 1 || mode == 2;
    double a = accel ? r.uniform(50, 5000) : 0;
    double vmax = speed ? r.uniform(10, 500) : 0;
    if (accel && !speed) {
        vmax = a * 0.5; // what the rig builder gives an axis without max_speed
    }
    int n = lookahead_ticks(vmax, a, rate);
    if (n > max_horizon) { // keep the ring within the test's memory: a shorter braking time
        vmax = a * (max_horizon - 2) / rate;
        n = lookahead_ticks(vmax, a, rate);
    }
    const bool limited = r.below(2) == 0;
    const double low = limited ? r.uniform(-130, 0) : -30000, high = limited ? r.uniform(0, 130) : 30000;

    motion_limits<T> limits{from_double<T>(low), from_double<T>(high), from_double<T>(vmax), from_double<T>(a)};
    const T dt = from_double<T>(dt_d);
    static T storage[max_horizon + 1];
    static double past[max_horizon + 1]; // clamped targets of ticks k − N … k − 1 (a ring)
    lookahead_ring<T> ahead(std::span<T>(storage, static_cast<std::size_t>(n) + 1));
    target_source source{r, rate};
    for (int j = 0; j <= n; ++j) {
        ahead.set(static_cast<std::size_t>(j), from_double<T>(source.next()));
    }
    auto clamped = [&](T v) {
        const double d = to_double(v);
        return d < to_double(limits.min) ? to_double(limits.min)
                                         : (d > to_double(limits.max) ? to_double(limits.max) : d);
    };
    motion_limiter<T> m(limits, from_double<T>(clamped(ahead.now())));
    // The limits as the number type holds them (what the envelope was given).
    const double vmax_t = to_double(limits.max_speed), a_t = to_double(limits.max_acceleration);
    const double dt_t = to_double(dt);
    const double sp = slack_of<T>::position, st = slack_of<T>::per_tick / dt_t;
    double x_prev = to_double(m.position()), v_prev = 0;
    int failures_here = 0;
    const int ticks = max_ticks / 3 + r.below(max_ticks - max_ticks / 3);
    for (int k = 0; k < ticks && failures_here == 0; ++k) {
        T floor, ceiling;
        ahead.bounds(static_cast<std::size_t>(n), floor, ceiling);
        const double x = to_double(m.step(ahead.now(), dt, floor, ceiling));
        // The band: clamped targets of ticks k − N … k + N.
        double lo = clamped(ahead.now()), hi = lo;
        for (int j = 0; j <= n; ++j) {
            const double v = clamped(ahead.at(static_cast<std::size_t>(j)));
            lo = v < lo ? v : lo;
            hi = v > hi ? v : hi;
        }
        for (int j = 0; j < n && j < k; ++j) {
            const double v = past[(k - 1 - j) % (n + 1)];
            lo = v < lo ? v : lo;
            hi = v > hi ? v : hi;
        }
        const double v = (x - x_prev) / dt_t;
        bool ok = x >= to_double(limits.min) - sp && x <= to_double(limits.max) + sp;
        ok = ok && (!speed || (v <= vmax_t + st && v >= -vmax_t - st));
        ok = ok && (a_t == 0 || k == 0 || (v - v_prev <= a_t * dt_t + 2 * st && v_prev - v <= a_t * dt_t + 2 * st));
        ok = ok && !(x > x_prev + sp && x > hi + sp) && !(x < x_prev - sp && x < lo - sp);
        if (!ok) {
            ++failures_here;
            kr::test::write_text("  case: rate ");
            kr::test::write_integer(rate);
            kr::test::write_text(" vmax ");
            kr::test::write_number(vmax_t);
            kr::test::write_text(" a ");
            kr::test::write_number(a_t);
            kr::test::write_text(" tick ");
            kr::test::write_integer(k);
            kr::test::write_text(" x ");
            kr::test::write_number(x);
            kr::test::write_text(" from ");
            kr::test::write_number(x_prev);
            kr::test::write_text(" v ");
            kr::test::write_number(v);
            kr::test::write_text(" v_prev ");
            kr::test::write_number(v_prev);
            kr::test::write_text(" band ");
            kr::test::write_number(lo);
            kr::test::write_text(" … ");
            kr::test::write_number(hi);
            kr::test::write_text("\n");
        }
        past[k % (n + 1)] = clamped(ahead.now());
        ahead.advance(from_double<T>(source.next()));
        v_prev = v;
        x_prev = x;
        ++stats.ticks;
    }
    ++stats.cases;
    stats.failures += failures_here;
}

template <typename T>
void property(std::uint64_t seed) {
    rng r(seed);
    case_stats stats;
    for (int mode = 0; mode < 4; ++mode) {
        for (int c = 0; c < cases_per_type; ++c) {
            run_case<T>(r, mode, stats);
        }
    }
    KR_CHECK(stats.failures == 0);
    KR_CHECK(stats.cases == 4 * cases_per_type);
}

// The jaw of issue 16: keys 0/0, 0.3/30, 0.35/30.05, 1.5/0 (linear), max_acceleration 500 only,
// limits 0…90, 100 Hz. A follower that reacts only to the present peaks near 45°.
template <typename T>
double jaw_peak() {
    constexpr int rate = 100;
    auto show = [](double t) {
        if (t <= 0.3) {
            return 100 * t;
        }
        if (t <= 0.35) {
            return 30 + (t - 0.3);
        }
        return t <= 1.5 ? 30.05 * (1.5 - t) / 1.15 : 0.0;
    };
    const double a = 500, top = a * 0.5; // no max_speed: what it can stop from within 0.5 s
    const int n = lookahead_ticks(top, a, rate);
    static T storage[64]; // n + 1 = 53 at 100 Hz
    lookahead_ring<T> ahead(std::span<T>(storage, static_cast<std::size_t>(n) + 1));
    for (int j = 0; j <= n; ++j) {
        ahead.set(static_cast<std::size_t>(j), from_double<T>(show(j / 100.0)));
    }
    motion_limiter<T> m({T(0), T(90), from_double<T>(top), from_double<T>(a)}, T(0));
    double peak = 0;
    for (int k = 0; k < 200; ++k) {
        T floor, ceiling;
        ahead.bounds(static_cast<std::size_t>(n), floor, ceiling);
        const double x = to_double(m.step(ahead.now(), from_double<T>(0.01), floor, ceiling));
        peak = x > peak ? x : peak;
        ahead.advance(from_double<T>(show((k + n + 1) / 100.0)));
    }
    return peak;
}

} // namespace

KR_TEST(lookahead_envelope_property_double) { property<double>(0x6b657972696701ull); }
KR_TEST(lookahead_envelope_property_q16_16) { property<q16_16>(0x6b657972696702ull); }

KR_TEST(lookahead_jaw_of_issue_16_peaks_at_the_shows_peak) {
    KR_CHECK(jaw_peak<double>() <= 30.05 + 1e-9);
    KR_CHECK(jaw_peak<double>() > 29.9); // it does get there
    KR_CHECK(jaw_peak<q16_16>() <= 30.05 + 8.0 / 65536);
    KR_CHECK(jaw_peak<q16_16>() > 29.9);
}

namespace {
// The ring's bounds are kept from tick to tick (advance updates them, a scan only when an
// extreme leaves the window or an entry is overwritten): against a scan of the window every
// time, over random advances (many equal values, so extremes leave often), overwrites, refills
// and windows of every length.
void ring_bounds_match_a_scan(std::uint64_t seed) {
    rng r(seed);
    for (int c = 0; c < 40; ++c) {
        q16_16 storage[48];
        const std::size_t size = 1 + static_cast<std::size_t>(r.below(48));
        lookahead_ring<q16_16> ring(std::span<q16_16>(storage, size));
        const int spread = 1 + r.below(8); // few distinct values: ties with the extremes
        auto value = [&] { return q16_16(r.below(spread) - spread / 2); };
        ring.fill(value());
        for (std::size_t i = 0; i < size; ++i) {
            ring.set(i, value());
        }
        std::size_t n = static_cast<std::size_t>(r.below(static_cast<int>(size)));
        for (int t = 0; t < 400; ++t) {
            const int what = r.below(40);
            if (what == 0) {
                ring.set(static_cast<std::size_t>(r.below(static_cast<int>(size))), value());
            } else if (what == 1) {
                n = static_cast<std::size_t>(r.below(static_cast<int>(size)));
            } else if (what == 2) {
                ring.fill(value());
            } else {
                ring.advance(value());
            }
            q16_16 lowest{}, highest{};
            ring.bounds(n, lowest, highest);
            q16_16 lo = ring.at(0), hi = ring.at(0);
            for (std::size_t i = 1; i <= n; ++i) {
                lo = ring.at(i) < lo ? ring.at(i) : lo;
                hi = hi < ring.at(i) ? ring.at(i) : hi;
            }
            KR_CHECK(lowest == lo);
            KR_CHECK(highest == hi);
        }
    }
}
} // namespace

KR_TEST(lookahead_ring_bounds_kept_between_ticks_match_a_scan) { ring_bounds_match_a_scan(0x72696e67ull); }
