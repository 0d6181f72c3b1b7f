// The safety envelope of one actuator, applied after interpolation every tick: a position
// clamp, a maximum speed and a maximum acceleration, by a follower that never overshoots.
//
// Per tick of length dt, with the target r first clamped to [min, max], the target's own
// velocity u = (r − r_previous)/dt and acceleration u' = (u − u_previous)/dt, and the error in
// the target's frame ε = r_previous − x (how far behind the output is where the target was):
//   1. braking speed: the fastest closing speed from which braking by b·dt per tick still stops
//      exactly on the target, with b = a − |u'| (at least a/4): the part of the acceleration
//      limit the target's own acceleration leaves. Moving at w this tick and then at w − b·dt,
//      w − 2b·dt, … covers (m + 1)·dt·(w − b·dt·m/2) with m = ⌊w/(b·dt)⌋, so for the distance |ε|
//          c(|ε|) = |ε|/((m + 1)·dt) + b·dt·m/2,   m ≈ ⌊√(1/4 + 2|ε|/(b·dt²)) − 1/2⌋ (then corrected)
//      — the discrete-time braking curve: its last step lands exactly, at a relative speed ≤ b·dt;
//   2. wanted velocity: u + sign(ε)·c(|ε|), held to ±v_max;
//   3. the velocity moves toward it by at most a·dt;
//   4. the position moves by v·dt — unless that would pass the target, in which case it lands
//      exactly on it. Passing means both: moving past the target's new position in the output's
//      own direction of travel, and ending the tick on the other side of the target than it
//      began (sampled at tick ends). A target that crosses a slower output by itself, or jumps
//      behind it, is not passed: the output keeps its velocity and chases it, never teleports.
// So the output never crosses the target within a tick (no overshoot), never exceeds v_max,
// tracks a moving target without lag once it has caught up (the u term), catches up with an
// accelerating or decelerating target within the limits (the b term), and settles exactly on a
// still one. The braking law is the discrete one, so 1 kHz is as stable as 10 Hz.
// The one exception to the acceleration limit: when the target jumps closer than the output can
// brake for, or decelerates harder than the limit while the output is on it, the output stops on
// the target rather than pass it — no overshoot has priority — and the event is counted as
// `forced_stop`. Each limit that changed the result is counted.
#pragma once

#include <cstdint>
#include <type_traits>

#include "kr/core/number/fixed.hpp"
#include "kr/core/number/fixed_divisor.hpp"
#include "kr/core/number/scalar.hpp"
#include "kr/core/number/wide_int.hpp"

namespace kr::core {

template <typename T>
struct motion_limits {
    T min{}; ///< position clamp (channel units)
    T max{};
    T max_speed{};        ///< units per second; 0 = unlimited
    T max_acceleration{}; ///< units per second²; 0 = unlimited
};

struct limit_counters {
    std::uint32_t clamped = 0;      ///< ticks whose target was outside [min, max]
    std::uint32_t speed = 0;        ///< ticks held to max_speed
    std::uint32_t acceleration = 0; ///< ticks whose speed change was held to max_acceleration
    std::uint32_t forced_stop = 0;  ///< landings that needed more than max_acceleration
    std::uint32_t lookahead = 0;    ///< ticks slowed to brake for the show's coming extreme
    std::uint32_t passed = 0;       ///< ticks it passed a target coming at it rather than exceed the limit
};

template <typename T>
class motion_limiter {
public:
    motion_limiter() = default;
    motion_limiter(const motion_limits<T>& limits, T start) noexcept : m_limits(limits) { reset(start); }

    /// Starts at rest at `position` (e.g. the last known pose at power-up).
    void reset(T position) noexcept {
        // Within its limits: a position outside them is one the envelope would never send.
        m_x = position < m_limits.min ? m_limits.min : (position > m_limits.max ? m_limits.max : position);
        position = m_x;
        m_v = T(0);
        m_previous_target = position;
        m_previous_speed = T(0);
        m_have_target = false;
        m_have_speed = false;
    }

    /// One tick of `dt` seconds toward `target`; returns the new position.
    T step(T target, T dt) noexcept { return step(target, dt, lowest_value(), highest_value()); }

    /// One tick toward `target`, knowing that the target stays within [floor, ceiling] over the
    /// look-ahead horizon (the lowest and highest it reaches from now until the output could
    /// have stopped from any speed it may have): the output never heads past them faster than it
    /// can brake for. Each tick, if moving at the chosen speed and then braking at
    /// max_acceleration would end beyond the ceiling (or floor), the speed is cut to the
    /// discrete braking speed for the distance left — never by more than max_acceleration·dt —,
    /// so the output's stopping point stays within the bounds it saw, and every position it
    /// takes lies within the target's range over the horizon before or after (docs/player.md).
    T step(T target, T dt, T floor, T ceiling) noexcept {
        const T zero(0);
        if (target < m_limits.min || target > m_limits.max) {
            ++m_counters.clamped;
            target = target < m_limits.min ? m_limits.min : m_limits.max;
        }
        const T vmax = m_limits.max_speed;
        const T a = m_limits.max_acceleration;
        const T u = (m_have_target && dt > zero) ? per_second(target - m_previous_target, dt) : zero;
        // The target's own acceleration, which the output must follow on top of closing in (only
        // the acceleration limit's braking uses it: a division a tick saved on the other axes).
        const T target_acceleration =
            (a > zero && m_have_speed && dt > zero) ? per_second(u - m_previous_speed, dt) : zero;
        m_have_speed = m_have_target;
        m_previous_target = target;
        m_previous_speed = u;
        m_have_target = true;
        const T e = target - m_x;
        // Close in on where the target would be had it kept last tick's position: the error in
        // the target's frame. (e itself already contains this tick's target motion u·dt.)
        const T relative = dt > zero ? e - u * dt : e;
        const T distance = abs(relative);
        const T direction = relative < zero ? T(-1) : T(1);

        // 1–2. The wanted velocity: the target's, plus closing at the braking speed.
        // Exactly on the target's path (most ticks of a show: the output tracks it) the closing
        // speed is 0 on both branches — braking_speed(0, …) is 0 — without their divisions (the
        // Cortex-M0's tick: about 2,700 instructions fewer in the example show).
        T closing = distance;
        if (distance != zero) {
            if (dt > zero && a > zero) {
                // Brake with what the target's own acceleration leaves of the limit (at least a
                // quarter of it), so that arriving never needs more than the limit.
                T budget = a - abs(target_acceleration);
                const T quarter = quarter_of(a);
                budget = budget < quarter ? quarter : budget;
                closing = braking_speed(distance, budget * dt, dt);
            } else if (dt > zero) {
                closing = per_second(distance, dt); // unlimited acceleration: close this tick
            }
        }
        T wanted = u + direction * closing;
        bool speed_limited = false;
        if (vmax > zero && abs(wanted) > vmax) {
            wanted = wanted < zero ? -vmax : vmax;
            speed_limited = true;
        }
        // 3. Toward it by at most a·dt.
        T v = wanted;
        if (a > zero && dt > zero) {
            const T dv_max = speed_step(dt);
            const T dv = wanted - m_v;
            if (abs(dv) > dv_max) {
                v = m_v + (dv > zero ? dv_max : -dv_max);
                ++m_counters.acceleration;
                speed_limited = false;
            }
        }
        if (speed_limited) {
            ++m_counters.speed;
        }
        // 3b. The look-ahead: not faster toward a bound than braking at a allows to stop on it.
        const bool bounded = floor > lowest_value() || ceiling < highest_value();
        bool late = false; // a bound came closer than braking at a can stop for (it moved)
        if (bounded) {
            auto within = [&](T b) { return b < m_limits.min ? m_limits.min : (b > m_limits.max ? m_limits.max : b); };
            floor = within(floor);
            ceiling = within(ceiling);
        }
        if (bounded && a > zero && dt > zero) {
            const T adt = speed_step(dt);
            // Only the bound it moves toward can be too close (both braking speeds are >= 0):
            // the other one's is not computed, nor is this one's where braking from v surely
            // stops short of it (most ticks: the bound is far) — v then stands for it.
            T up = zero;
            T down = zero;
            if (v > zero && ceiling > m_x) {
                up = stops_within(v, ceiling - m_x, adt, dt) ? v : braking_speed(ceiling - m_x, adt, dt);
            } else if (v < zero && m_x > floor) {
                down = stops_within(v, m_x - floor, adt, dt) ? zero - v : braking_speed(m_x - floor, adt, dt);
            }
            if (v > up) {
                const T slowest = m_v - adt; // braking harder than a is not allowed
                v = up > slowest ? up : slowest;
                late = !(up > slowest);
                ++m_counters.lookahead;
            } else if (v < -down) {
                const T slowest = m_v + adt;
                v = -down < slowest ? -down : slowest;
                late = !(-down < slowest);
                ++m_counters.lookahead;
            }
        }
        // 4. Move, landing exactly on the target rather than passing it.
        const T step = v * dt;
        // It passes the target when it would move past the target's new position in its own
        // direction of travel (reaches_new) *and* end the tick on the other side of the target
        // than it began, both sampled at tick ends (flips). A target that moves across a slower
        // output by itself, or jumps behind it, is no passing: the output keeps its velocity
        // (and chases) rather than teleport.
        const T after = e - step;
        const bool reaches_new = (step > zero) == (e > zero) && abs(step) >= abs(e);
        const bool flips = relative >= zero ? after <= zero : after >= zero;
        const bool reaches = e == zero || (reaches_new && flips);
        if (reaches) {
            // Land exactly on the target; the velocity is the distance actually moved this tick
            // (the target's own speed while tracking it, at most a·dt at the end of a braking).
            const T landed = dt > zero ? per_second(e, dt) : zero;
            const bool forced = a > zero && abs(landed - m_v) > speed_step(dt) * from_double<T>(1.000001);
            if (!forced || !bounded) {
                if (forced) {
                    ++m_counters.forced_stop; // the target came closer than the output could brake for
                }
                m_v = landed;
                m_x = target;
                return m_x;
            }
            // With the look-ahead the target is not the bound: landing would need more than the
            // acceleration limit (a target coming head-on), so the output brakes within the limit
            // and passes it, staying inside the range the show had over the horizon.
            ++m_counters.passed;
        }
        T moved = step;
        if (bounded && !late) {
            // Rounding guard (fixed point rounds every v·dt of a braking): never end a tick
            // past the bound it was braking for.
            if (moved > zero && m_x <= ceiling && m_x + moved > ceiling) {
                moved = ceiling - m_x;
            } else if (moved < zero && m_x >= floor && m_x + moved < floor) {
                moved = floor - m_x;
            }
        }
        if (is_fixed_v<T> && moved == zero && e != zero && abs(e) <= from_double<T>(16.0 / 65536)) {
            // Fixed point: a few steps of the number type away and moving less than one a tick
            // (the rounding of v·dt): arrive, or it would wait there for ever.
            m_v = dt > zero ? per_second(e, dt) : zero;
            m_x = target;
            return m_x;
        }
        const T unclamped = m_x + moved;
        // Rounding may not take it past its limits either.
        const T x = unclamped < m_limits.min ? m_limits.min : (unclamped > m_limits.max ? m_limits.max : unclamped);
        if (x != unclamped) {
            moved = x - m_x;
        }
        m_x = x;
        m_v = moved == step ? v : (dt > zero ? per_second(moved, dt) : zero);
        return m_x;
    }

    [[nodiscard]] T position() const noexcept { return m_x; }
    /// Where braking at max_acceleration from now stops (discrete: v·dt per tick, v falling by
    /// a·dt; the continuous v²/2a): the position itself without an acceleration limit.
    [[nodiscard]] T stopping_point(T dt) const noexcept {
        const T zero(0);
        const T a = m_limits.max_acceleration;
        if (!(a > zero) || !(dt > zero) || m_v == zero) {
            return m_x;
        }
        const T speed = abs(m_v);
        const T adt = a * dt;
        // m ticks at v − a·dt, v − 2a·dt, … while positive: m·dt·(v − a·dt·(m + 1)/2)
        const int m = whole_part(speed / adt);
        const T distance = T(m) * dt * (speed - adt * T(m + 1) * from_double<T>(0.5));
        T stop = m_v > zero ? m_x + distance : m_x - distance;
        return stop < m_limits.min ? m_limits.min : (stop > m_limits.max ? m_limits.max : stop);
    }
    [[nodiscard]] T velocity() const noexcept { return m_v; }
    [[nodiscard]] const limit_counters& counters() const noexcept { return m_counters; }
    [[nodiscard]] const motion_limits<T>& limits() const noexcept { return m_limits; }

    /// The discrete braking speed for distance d ≥ 0 at a speed change of at most adt a tick:
    /// the fastest speed from which braking stops within d (step 1 above; in fixed point
    /// planned for 1/64 less than adt, see inside).
    static T braking_speed(T d, T adt, T dt) noexcept {
        const T half = from_double<T>(0.5);
        if constexpr (is_fixed_v<T>) {
            // Fixed point rounds every tick's v·dt, so the output rides the braking curve only
            // to within a step, and a braking at the full limit cannot make up for being a hair
            // above it: the excess grows by 1/(m + 1) a tick (the curve falls faster than a·dt
            // where it was passed) and ends as a landing beyond the limit, or an overshoot. The
            // curve is planned for 1/64 less than the limit: a·dt is then always enough to get
            // back on it.
            adt = adt - T::from_raw(adt.raw() >> 6);
        }
        int m = braking_ticks(d, adt, dt);
        for (int attempt = 0; attempt < 3; ++attempt) {
            const T v = d / (T(m + 1) * dt) + adt * T(m) * half;
            const int fits = compare_ticks(v, adt, m); // the m that v really has, against m
            if (fits == 0) {
                return v;
            }
            m = fits < 0 ? m - 1 : m + 1;
        }
        return d / (T(m + 1) * dt) + adt * T(m) * half;
    }

    /// Whether moving at |v| now surely leaves braking_speed(d, adt, dt) at or above |v|, found
    /// with a few products where braking_speed takes a division and a square root (fixed point;
    /// floating point answers false: it computes the speed). Braking from w by b = adt·63/64 a
    /// tick covers S(w) = dt·(m + 1)·(w − m·b/2), m = ⌊w/b⌋, and (m + 1)(x − m/2) ≤ (x + 1/2)²/2
    /// for x = w/b, so S(w) ≤ dt·(w + b/2)²/(2b). braking_speed(d) is within one step of the
    /// smallest d/((m + 1)·dt) + m·b/2 over m, which is the w with S(w) = d. So when S(|v| + 2
    /// steps) ≤ d by that bound, braking_speed(d) ≥ |v|: in raw units dt·(2|v| + 4 + b)² ≤
    /// 2^(frac+3)·b·d, compared in 96 bits. Ranges where braking_speed's products could
    /// saturate (m·b beyond Q16.16) answer false.
    static bool stops_within(T v, T d, T adt, T dt) noexcept {
        if constexpr (is_fixed_v<T>) {
            constexpr int frac = T::frac_bits;
            static_assert(frac + 3 < 32);
            const std::int32_t b = adt.raw() - (adt.raw() >> 6);
            const std::uint32_t speed =
                v.raw() < 0 ? 0u - static_cast<std::uint32_t>(v.raw()) : static_cast<std::uint32_t>(v.raw());
            if (speed >= (1u << 29) || b <= 0 || b >= (1 << 29) || d.raw() <= 0 || dt.raw() <= 0 ||
                dt.raw() >= (1 << 19)) {
                return false;
            }
            const auto t = static_cast<std::uint32_t>(dt.raw());
            const std::uint64_t bd =
                detail::umul32x32(static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(d.raw()));
            // m(m + 1) ≈ 2^(frac+1)·d/(b·dt) stays below (2^31/b)²/2: m·b cannot saturate.
            if (bd > (static_cast<std::uint64_t>(t) << (61 - frac - 1))) {
                return false;
            }
            const std::uint32_t x = 2u * speed + 4u + static_cast<std::uint32_t>(b); // < 2^31
            const std::uint64_t x2 = detail::umul32x32(x, x);
            const std::uint64_t low = detail::umul32x32(static_cast<std::uint32_t>(x2), t);
            const std::uint64_t high = detail::umul32x32(static_cast<std::uint32_t>(x2 >> 32), t) + (low >> 32);
            const std::uint64_t rhs_high = bd >> (32 - (frac + 3));
            const auto rhs_low = static_cast<std::uint32_t>(bd << (frac + 3));
            return high < rhs_high || (high == rhs_high && static_cast<std::uint32_t>(low) <= rhs_low);
        } else {
            (void)v, (void)d, (void)adt, (void)dt;
            return false;
        }
    }

private:
    // a·dt, the most the speed may change in a tick, for the tick's dt (the same every tick):
    // computed once, not three times a tick.
    T speed_step(T dt) noexcept {
        if (m_speed_step_dt != dt) {
            m_speed_step_dt = dt;
            m_speed_step = m_limits.max_acceleration * dt;
        }
        return m_speed_step;
    }

    // x / dt (dt > 0). dt is the same every tick: in fixed point its prepared reciprocal gives
    // the same quotient as the division, without a Cortex-M0's software division loop.
    T per_second(T x, T dt) noexcept {
        if (x == T(0)) {
            return x; // what the division gives (±0 in floating point, dt > 0): a held target, a landing
        }
        if constexpr (is_fixed_v<T>) {
            if (m_dt_divisor.den() != dt) {
                m_dt_divisor = fixed_divisor<T>(dt);
            }
            return m_dt_divisor.divide(x);
        } else {
            return x / dt;
        }
    }

    static T highest_value() noexcept {
        if constexpr (is_fixed_v<T>) {
            return T::max();
        } else {
            return T(1e300);
        }
    }
    static T lowest_value() noexcept {
        if constexpr (is_fixed_v<T>) {
            return T::lowest();
        } else {
            return T(-1e300);
        }
    }

    // a / 4 for a > 0, as the division rounds it (half away from zero), without dividing.
    static T quarter_of(T a) noexcept {
        if constexpr (is_fixed_v<T>) {
            return T::from_raw(static_cast<std::int32_t>((static_cast<std::int64_t>(a.raw()) + 2) >> 2));
        } else {
            return a / T(4);
        }
    }

    static int whole_part(T v) noexcept {
        if constexpr (is_fixed_v<T>) {
            return v.raw() >> T::frac_bits;
        } else {
            return static_cast<int>(v);
        }
    }

    // b(d) of step 1: the exact discrete braking speed for distance d ≥ 0.
    // ⌊√(1/4 + 2d/(adt·dt)) − 1/2⌋: the ticks of braking the distance d takes (the largest m
    // with m(m + 1) ≤ 2d/(a·dt²)).
    static int braking_ticks(T d, T adt, T dt) noexcept {
        if constexpr (is_fixed_v<T>) {
            // In 64-bit integers: at 1 kHz a·dt² is a few Q16.16 steps, far too coarse to divide by.
            if (d.raw() <= 0 || adt.raw() <= 0 || dt.raw() <= 0) {
                return 0;
            }
            std::uint64_t num = static_cast<std::uint64_t>(d.raw()) << (T::frac_bits + 1); // 2d
            std::uint64_t den = static_cast<std::uint64_t>(adt.raw()) * static_cast<std::uint64_t>(dt.raw());
            while (den > 0xFFFFFFFFu) {
                den >>= 1;
                num >>= 1;
            }
            const detail::udiv_result q = detail::udiv64_32(num, static_cast<std::uint32_t>(den));
            constexpr std::uint32_t most = 32766; // T(m + 1) must hold
            if (q.overflow) {
                return static_cast<int>(most);
            }
            std::uint32_t m = detail::isqrt64(q.quotient).root;
            if (static_cast<std::uint64_t>(m) * (m + 1) > q.quotient) {
                --m;
            }
            return static_cast<int>(m > most ? most : m);
        } else {
            const int m = whole_part(sqrt(from_double<T>(0.25) + T(2) * d / (adt * dt)) - from_double<T>(0.5));
            return m < 0 ? 0 : m;
        }
    }

    // The sign of whole_part(v / adt) − m, for v >= 0 and m >= 0. In fixed point without the
    // division: the quotient q = ⌊v·2^16/adt + 1/2⌋ (as the division rounds it) is below m·2^16
    // exactly when 2·v·2^16 < (2·m·2^16 − 1)·adt, and at least (m + 1)·2^16 exactly when
    // 2·v·2^16 >= (2·(m + 1)·2^16 − 1)·adt — also where the division saturates (m < 32767).
    static int compare_ticks(T v, T adt, int m) noexcept {
        if constexpr (is_fixed_v<T>) {
            if (adt.raw() > 0 && v.raw() >= 0 && m >= 0 && m < 32767) {
                const std::uint64_t twice = static_cast<std::uint64_t>(v.raw()) << (T::frac_bits + 1);
                const auto den = static_cast<std::uint32_t>(adt.raw());
                const auto below = (static_cast<std::uint32_t>(m) << (T::frac_bits + 1)) - 1u;
                const auto above = (static_cast<std::uint32_t>(m + 1) << (T::frac_bits + 1)) - 1u;
                if (m > 0 && twice < detail::umul32x32(below, den)) {
                    return -1;
                }
                return twice >= detail::umul32x32(above, den) ? 1 : 0;
            }
        }
        const int fits = whole_part(v / adt);
        return fits < m ? -1 : (fits > m ? 1 : 0);
    }

    motion_limits<T> m_limits{};
    T m_x{};
    T m_v{};
    T m_previous_target{};
    T m_previous_speed{};
    bool m_have_target = false;
    bool m_have_speed = false;
    limit_counters m_counters{};
    T m_speed_step{};    // a·dt for m_speed_step_dt
    T m_speed_step_dt{}; // (a·0 = 0: right before the first tick too)
    struct no_divisor {};
    [[no_unique_address]] std::conditional_t<is_fixed_v<T>, fixed_divisor<T>, no_divisor> m_dt_divisor{};
};

} // namespace kr::core
