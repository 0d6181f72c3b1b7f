// Where a play is, when something other than the tick index says so. By default show time
// follows the tick index (tick k of the play is k periods × --speed in); a play locked to its
// soundtrack asks the sound card instead (audio_clock.hpp), and timecode will do the same.
// The tick keeps its absolute deadlines either way: only the source of show time changes.
#pragma once

#include <cstdint>

#include "kr/core/time.hpp"

namespace kr::player {

class play_timebase {
public:
    virtual ~play_timebase() = default;
    /// Show time elapsed since the play began (µs, before loops and --from are applied) at tick
    /// j of the play (0 = its first frame), for the current tick and the look-ahead's later ones.
    [[nodiscard]] virtual core::micros elapsed(std::int64_t j) const noexcept = 0;
    /// Changes when the timebase jumps (a seek, a relocation): the player then samples its
    /// look-ahead afresh, and the envelope takes the new targets as it takes any other.
    [[nodiscard]] virtual std::uint32_t generation() const noexcept = 0;
};

} // namespace kr::player
