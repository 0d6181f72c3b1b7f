// The targets one axis will be given over the next ticks — now (tick k) and the n after it —,
// so that its safety envelope can brake in time for what the show does next
// (motion_limiter::step with floor and ceiling). A ring over storage someone else owns; the
// player fills it ahead of time from the show (it knows the show's future) and advances it by
// one tick each tick.
#pragma once

#include <cstddef>
#include <span>

namespace kr::core {

/// The look-ahead of an axis, in ticks: the time to stop from `top_speed` at
/// `max_acceleration`, plus two ticks (the tick it decides in and the one it lands in); 0
/// without an acceleration limit (the envelope then lands on any target within a tick).
[[nodiscard]] constexpr int lookahead_ticks(double top_speed, double max_acceleration, int rate_hz) noexcept {
    if (!(max_acceleration > 0) || !(top_speed > 0) || rate_hz <= 0) {
        return 0;
    }
    const double ticks = top_speed / max_acceleration * rate_hz;
    auto n = static_cast<int>(ticks);
    n += static_cast<double>(n) < ticks - 1e-9 ? 1 : 0;
    return n + 2;
}

template <typename T>
class lookahead_ring {
public:
    lookahead_ring() noexcept = default;
    /// Ticks now … now + storage.size() − 1.
    explicit lookahead_ring(std::span<T> storage) noexcept : m_slots(storage) {}

    [[nodiscard]] std::size_t size() const noexcept { return m_slots.size(); }
    /// Every coming tick gets `v` (a target that no longer changes: homing, the stop ramp).
    void fill(T v) noexcept {
        for (T& s : m_slots) {
            s = v;
        }
        m_head = 0;
    }
    /// The target `ahead` ticks from now (0 = now; below size()).
    void set(std::size_t ahead, T v) noexcept { m_slots[index(ahead)] = v; }
    // Inlined: the look-ahead reads dozens of entries a tick, and a call costs more than the read.
    [[gnu::always_inline]] [[nodiscard]] T at(std::size_t ahead) const noexcept { return m_slots[index(ahead)]; }
    [[nodiscard]] T now() const noexcept { return m_slots[m_head]; }
    [[nodiscard]] T newest() const noexcept { return at(m_slots.size() - 1); }
    /// The next tick: now's entry is dropped and `newest` becomes the last one.
    void advance(T newest) noexcept {
        m_slots[m_head] = newest;
        m_head = m_head + 1 == m_slots.size() ? 0 : m_head + 1;
    }
    /// The lowest and highest target over now … now + n (n below size()). By pointer, into
    /// locals: the player calls it for every axis every tick, and an index with its wrap test
    /// and stores through the references made it a Cortex-M0's largest part of the tick's own
    /// code.
    void bounds(std::size_t n, T& lowest, T& highest) const noexcept {
        const T* p = m_slots.data() + m_head;
        const T* const first = m_slots.data();
        const T* const end = first + m_slots.size();
        T lo = *p;
        T hi = lo;
        for (std::size_t i = 0; i < n; ++i) {
            p = p + 1 == end ? first : p + 1;
            const T v = *p;
            lo = v < lo ? v : lo;
            hi = hi < v ? v : hi;
        }
        lowest = lo;
        highest = hi;
    }

private:
    // No division: a Cortex-M0 has no divide instruction.
    [[gnu::always_inline]] [[nodiscard]] std::size_t index(std::size_t ahead) const noexcept {
        const std::size_t i = m_head + ahead;
        return i >= m_slots.size() ? i - m_slots.size() : i;
    }

    std::span<T> m_slots;
    std::size_t m_head = 0;
};

} // namespace kr::core
