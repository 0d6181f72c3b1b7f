// The show clock locked to the sound card. Every position reading of the card (frame, monotonic
// time) goes into a 4 s window; a robust line through them (reference_line: least squares
// through the readings' core, late readings left out) says which frame plays at any moment,
// with the card's true rate (a card 0.1 % fast is followed, not drifted from). At each tick the
// show time is that line at the tick's time, less the output latency (the DAC and amplifier
// after the card's own queue; FPP measured 22–160 ms on real boards).
//
// The show time does not follow the line blindly: from tick to tick it advances by one period
// at the fitted rate, corrected by at most `max_slew` of a period toward the line (so motion
// never lurches for a noisy reading), unless it is more than `jump_us` off — a seek or a
// stall — when it jumps (the generation changes, and the player re-samples its look-ahead:
// a jump is a new target for the envelope, not a reason to overshoot). Until the card has
// given `lock_readings` readings (0.16 s on a card with 10 ms periods) the show holds at its first frame: the motion
// waits for the sound, and then starts from a line, not from one reading that may be late.
#pragma once

#include <array>
#include <cstdint>

#include "kr/firmware/player/clock_follower.hpp"
#include "kr/firmware/player/play_timebase.hpp"
#include "kr/firmware/player/reference_line.hpp"
#include "kr/hal/audio_output.hpp"

namespace kr::player {

struct audio_clock_options {
    int tick_rate_hz = 100;
    core::micros latency_us = 0;        ///< output latency: the sound is heard this long after the card plays it
    core::micros window_us = 4'000'000; ///< the fit's window
    core::micros outlier_us = 1000;     ///< readings further off the line's core are never in the fit
    std::size_t lock_readings = 16;     ///< readings before the first lock (and again after a jump)
    double max_slew = 0.05;             ///< the most a tick's advance is corrected, as a fraction of a period
    core::micros jump_us = 50'000;      ///< further off than this: jump instead of slewing
};

struct audio_clock_stats {
    std::uint64_t readings = 0;  ///< position readings taken in
    std::uint64_t rejected = 0;  ///< of the window's readings, left out of the last fit as outliers
    std::uint32_t jumps = 0;     ///< times the show time jumped to the card (the first lock included)
    double rate_ratio = 1;       ///< the card's fitted rate over its nominal rate
    core::micros last_error = 0; ///< show time minus the line at the last tick (µs)
    bool locked = false;         ///< the show follows the card (it had lock_readings readings)
};

class audio_clock final : public play_timebase {
public:
    audio_clock(const hal::audio_output& card, const audio_clock_options& options) noexcept;

    /// Starts a play: the show time is 0 until the card reports.
    void restart() noexcept;
    /// Tick `j` of the play is due at monotonic time `now` (its deadline, as the tick loop
    /// gives it): takes the card's newest reading and settles the show time of this tick (call
    /// before the player's tick).
    void on_tick(std::int64_t j, core::micros now) noexcept;

    [[nodiscard]] core::micros elapsed(std::int64_t j) const noexcept override { return m_follower.elapsed(j); }
    [[nodiscard]] std::uint32_t generation() const noexcept override { return m_follower.generation(); }
    [[nodiscard]] audio_clock_stats stats() const noexcept;

    /// The fitted line: the show time (µs of the stream) heard at monotonic time t; false
    /// before there are enough readings.
    [[nodiscard]] bool heard_at(core::micros t, double& show_us) const noexcept;

private:
    const hal::audio_output& m_card;
    audio_clock_options m_options;
    reference_line m_line;
    clock_follower m_follower;
    std::uint64_t m_sequence = 0;
    std::uint64_t m_readings = 0;
};

} // namespace kr::player
