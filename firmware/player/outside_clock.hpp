// A clock outside the player that a play follows (timecode from a show controller): each tick
// it is asked to settle the tick's show time, it provides the play's timebase, and it can end
// the play (the timecode stopped).
#pragma once

#include <cstdint>

#include "kr/firmware/player/play_timebase.hpp"

namespace kr::player {

class outside_clock {
public:
    virtual ~outside_clock() = default;
    /// Tick j of the play, due at `now`: take in what arrived, settle the show time (the tick
    /// thread; must not block).
    virtual void on_tick(std::int64_t j, core::micros now) noexcept = 0;
    [[nodiscard]] virtual const play_timebase& timebase() const noexcept = 0;
    /// The clock has stopped for good: the play stops (with its stop ramp).
    [[nodiscard]] virtual bool ended() const noexcept = 0;
};

} // namespace kr::player
