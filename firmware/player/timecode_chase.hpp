// The show clock chasing SMPTE timecode (LTC from a show controller or a video player): each
// decoded frame says which timecode began at which monotonic time (its own sample position in
// the capture, mapped to the clock — not when it was decoded). Show time is the timecode less
// `tc_start`.
//
// States: WAITING for timecode; LOCKING while `lock_frames` frames in a row agree (each one
// frame on, in timecode and in time); LOCKED: a line through the frames (reference_line) leads
// the show time, slew-limited (clock_follower); FREEWHEEL when frames stop coming (a dropout):
// the line runs on at the timecode's own rate for up to `freewheel_us`; then STOPPED — the
// timecode has stopped and so does the show. A frame more than `relocate_us` off the line is a
// jump in the timecode (a seek on the show controller): the show relocates to it at once, and
// the envelope takes the new targets as any other.
#pragma once

#include <cstdint>

#include "kr/firmware/player/clock_follower.hpp"
#include "kr/firmware/player/play_timebase.hpp"
#include "kr/firmware/player/reference_line.hpp"

namespace kr::player {

enum class chase_state : std::uint8_t { waiting, locking, locked, freewheel, stopped };
[[nodiscard]] const char* to_string(chase_state s) noexcept;

struct timecode_options {
    int tick_rate_hz = 100;
    double frames_per_second = 25;
    double tc_start_s = 0; ///< the timecode of show time 0
    int lock_frames = 4;   ///< frames in a row that agree before the show follows
    core::micros freewheel_us = 1'000'000;
    core::micros relocate_us = 100'000; ///< a frame further off the line: the timecode jumped
};

struct timecode_stats {
    std::uint64_t frames = 0;      ///< frames taken in
    std::uint64_t invalid = 0;     ///< frames that did not follow their predecessor while locking
    std::uint32_t dropouts = 0;    ///< times the frames stopped coming while locked (freewheel)
    std::uint32_t relocations = 0; ///< jumps of the timecode followed
    std::uint32_t jumps = 0;       ///< show time jumps (the first lock and the relocations)
    core::micros last_error = 0;   ///< show time minus the line at the last tick
    double rate_ratio = 1;         ///< timecode seconds per second of the clock
};

class timecode_chase final : public play_timebase {
public:
    explicit timecode_chase(const timecode_options& options) noexcept;

    /// A decoded frame: timecode `timecode_s` began at monotonic time `at`.
    void add_frame(core::micros at, double timecode_s) noexcept;
    /// Tick j of the play, due at `now`: settles its show time (before the player's tick).
    void on_tick(std::int64_t j, core::micros now) noexcept;

    [[nodiscard]] core::micros elapsed(std::int64_t j) const noexcept override { return m_follower.elapsed(j); }
    [[nodiscard]] std::uint32_t generation() const noexcept override { return m_follower.generation(); }
    [[nodiscard]] chase_state state() const noexcept { return m_state; }
    [[nodiscard]] timecode_stats stats() const noexcept;

private:
    timecode_options m_options;
    reference_line m_line;
    clock_follower m_follower;
    chase_state m_state = chase_state::waiting;
    core::micros m_last_at = 0;
    double m_last_show_us = 0;
    int m_agreeing = 0;
    timecode_stats m_stats;
};

} // namespace kr::player
