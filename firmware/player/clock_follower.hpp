// The show time of a play that follows an outside clock (a sound card, a timecode), tick by
// tick. Each tick is given where the outside clock says the show is (its target) and how fast
// that clock runs; the show time then advances one period at that rate, corrected toward the
// target by at most `max_slew` of a period — so one odd reading cannot make the motion lurch —
// unless it is more than `jump_us` off, or this is the first lock: then it jumps to the target,
// and the generation changes (the player re-samples its look-ahead: a jump is a new target for
// the envelope, never a reason to overshoot). Without a target it runs on at the last rate.
#pragma once

#include <cstdint>

#include "kr/firmware/player/play_timebase.hpp"

namespace kr::player {

struct follower_options {
    int tick_rate_hz = 100;
    double max_slew = 0.05;        ///< the most a tick's advance is corrected, as a fraction of a period
    core::micros jump_us = 50'000; ///< further off than this: jump instead of slewing
};

class clock_follower final : public play_timebase {
public:
    explicit clock_follower(const follower_options& options) noexcept;

    /// A new play: show time 0, not locked, a new generation.
    void restart() noexcept;
    /// Tick j (of the play). `have`: the outside clock puts the show at `target` µs for this
    /// tick, running at `rate` (its µs per monotonic µs). `hold_first`: until locked, no target or a target
    /// at or before 0 holds the show at its first frame (the motion waits for the sound).
    void follow(std::int64_t j, bool have, double target, double rate, bool hold_first) noexcept;
    /// The next target is taken at once (a relocation, a lock again): as the first lock.
    void unlock() noexcept { m_locked = false; }
    /// Tick j holds the show time where it is (and the look-ahead expects it to stay).
    void hold(std::int64_t j) noexcept {
        m_tick = j;
        m_advance_us = 0;
    }

    [[nodiscard]] core::micros elapsed(std::int64_t j) const noexcept override;
    [[nodiscard]] std::uint32_t generation() const noexcept override { return m_generation; }
    [[nodiscard]] bool locked() const noexcept { return m_locked; }
    [[nodiscard]] std::uint32_t jumps() const noexcept { return m_jumps; }
    /// Show time minus the target at the last tick that had one (µs).
    [[nodiscard]] core::micros last_error() const noexcept { return m_last_error; }
    [[nodiscard]] double show_us() const noexcept { return m_show_us; }

private:
    follower_options m_options;
    double m_period_us;
    std::int64_t m_tick = -1;
    double m_show_us = 0;
    double m_advance_us = 0;
    bool m_locked = false;
    std::uint32_t m_generation = 0;
    std::uint32_t m_jumps = 0;
    core::micros m_last_error = 0;
};

} // namespace kr::player
