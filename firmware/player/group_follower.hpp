// A play that follows another player's (keyrig serve --follow G): the group's master publishes
// where its play is — which show, its play time, the instant that applies to — ten times a
// second, and the readings reach this play through a mailbox (the newest only), already moved
// onto this player's loop clock. Positions carry the instant they apply to, so how long they
// took to arrive does not shift them. A line through the last second of them (reference_line)
// gives the master's play time at any tick, at the master's own rate, and the show time follows
// it slew-limited (clock_follower: at most 5 % of a period a tick), so the motion never lurches;
// a master that jumps (a seek, a restart of the show) is followed at once, and the envelope
// takes the jump as any other. Readings of another show, or from before this play's first
// frame (the master's previous play), are not this play's. Without readings the play runs on at
// the master's last rate — a master that goes quiet never stops a follower; before the first
// one it runs on its own ticks.
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>

#include "kr/firmware/player/clock_follower.hpp"
#include "kr/firmware/player/outside_clock.hpp"
#include "kr/firmware/player/reference_line.hpp"
#include "kr/hal/newest_frame_mailbox.hpp"

namespace kr::player {

/// One position of the master: its play of show `show_key` was at `play_time_us` (--from plus
/// the time since its first frame) at `at` on this player's loop clock.
struct group_position {
    std::uint64_t show_key = 0;
    core::micros at = 0;
    core::micros play_time_us = 0;
};
using group_positions = hal::newest_frame_mailbox<group_position>;

/// A show's name as a number a tick can compare (FNV-1a, 64 bits).
[[nodiscard]] std::uint64_t show_key(std::string_view name) noexcept;

struct group_follow_options {
    int tick_rate_hz = 100;
    std::uint64_t show_key = 0; ///< this play's show
    core::micros from_us = 0;   ///< this play's --from: play time − from = its elapsed show time
    core::micros window_us = 1'000'000;
    core::micros jump_us = 100'000; ///< further off than this: the master jumped
    double max_slew = 0.05;         ///< of a period, a tick
};

struct group_follow_stats {
    std::uint64_t readings = 0; ///< positions taken in
    std::uint64_t ignored = 0;  ///< positions of another show or an earlier play
    std::uint32_t jumps = 0;    ///< show time jumps (the first lock, the master's jumps)
    core::micros last_error = 0;
    double rate = 1; ///< the master's play time per µs of this clock
    bool locked = false;
};

class group_follower final : public outside_clock {
public:
    /// `positions` is shared with whoever fills it (keyrig serve's command thread); this play
    /// takes from it on the tick thread only.
    group_follower(const group_follow_options& options, std::shared_ptr<group_positions> positions) noexcept;

    void on_tick(std::int64_t j, core::micros now) noexcept override;
    [[nodiscard]] const play_timebase& timebase() const noexcept override { return m_follower; }
    [[nodiscard]] bool ended() const noexcept override { return false; }
    [[nodiscard]] group_follow_stats stats() const noexcept;

private:
    group_follow_options m_options;
    std::shared_ptr<group_positions> m_positions;
    reference_line m_line;
    clock_follower m_follower;
    core::micros m_first_frame = 0; ///< this play's first frame, on the loop clock
    bool m_started = false;
    bool m_have = false;
    group_follow_stats m_stats;
};

} // namespace kr::player
