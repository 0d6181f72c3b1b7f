// Where an outside clock is, from its readings: (monotonic time, its position in µs) pairs —
// a sound card's playback position, a timecode's frame starts. A line through the readings of
// the last window gives the position at any moment at the clock's true rate. The line is robust
// to readings that are off: least squares first, then twice the median and the median absolute
// deviation of the residuals find the readings' core (at least `core_floor_us` and at most
// `outlier_us` wide either side), and least squares again through the core alone. Readings
// taken late — the reading thread preempted on a busy machine, so a position older than its
// timestamp says — all fall on one side of the line; a plain fit is pulled toward them, the
// median is not while fewer than half are late. A reading further than `jump_us` off the line
// means the clock jumped (a seek, a stall): the readings before it go.
#pragma once

#include <array>
#include <cstdint>

#include "kr/core/time.hpp"

namespace kr::player {

class reference_line {
public:
    reference_line(core::micros window_us, core::micros outlier_us, core::micros jump_us) noexcept
        : m_window_us(window_us), m_outlier_us(outlier_us), m_jump_us(jump_us) {}

    void clear() noexcept;
    /// A reading; refits. Returns true when it jumped (the window was cleared for it).
    bool add(core::micros at, double position_us) noexcept;
    /// The position at monotonic time t: from the line once there are 4 readings, else from the
    /// newest reading at the last fitted rate; false without readings.
    [[nodiscard]] bool at(core::micros t, double& position_us) const noexcept;
    [[nodiscard]] bool fitted() const noexcept { return m_fitted; }
    [[nodiscard]] std::size_t count() const noexcept { return m_count; }
    /// Position µs per monotonic µs (1 for a clock exactly on time).
    [[nodiscard]] double rate() const noexcept { return m_rate; }
    /// Readings of the window left out of the last fit.
    [[nodiscard]] std::uint64_t rejected() const noexcept { return m_rejected; }

private:
    struct reading {
        core::micros at;
        double position;
    };
    void fit() noexcept;
    [[nodiscard]] bool at_line(core::micros t, double& position_us) const noexcept;
    [[nodiscard]] const reading& newest() const noexcept { return m_window[(m_first + m_count - 1) % capacity]; }

    // 1024 readings: a 4 s window at up to 250 a second (a card with 4 ms periods). A fit is
    // O(capacity), on the tick that takes a reading (tens of µs), without allocating.
    static constexpr std::size_t capacity = 1024;
    static constexpr core::micros core_floor_us = 100; // a core narrower than this is not trimmed further
    core::micros m_window_us, m_outlier_us, m_jump_us;
    std::array<reading, capacity> m_window{};
    std::array<double, capacity> m_scratch{}; // residuals, for their median
    std::size_t m_first = 0, m_count = 0;
    bool m_fitted = false;
    core::micros m_t0 = 0;
    double m_a = 0, m_b = 1, m_rate = 1;
    std::uint64_t m_rejected = 0;
};

} // namespace kr::player
