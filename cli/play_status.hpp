// The status of a play (keyrig play --status json, keyrig serve's status topic): a snapshot the
// tick thread takes without allocating or waiting — plain data, fixed size, handed over through a
// mailbox — and its JSON, made on another thread (docs/cli.md lists the fields).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kr/firmware/player/audio_clock.hpp"
#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/firmware/player/timecode_chase.hpp"
#include "kr/hal/audio_output.hpp"
#if defined(KR_HAVE_AUDIO)
#include "kr/firmware/boards/linux/ltc_input.hpp"
#endif

namespace kr::cli {

/// What the loop hands the printer once a second: plain data, fixed size.
struct status_snapshot {
    static constexpr std::size_t max_axes = 128;
    static constexpr std::size_t max_devices = 32;
    player::player_state state = player::player_state::idle;
    player::stop_reason reason = player::stop_reason::none;
    double show_time = 0;
    std::uint32_t plays = 0;
    player::loop_stats loop;
    std::size_t axis_count = 0;
    player::axis_status axes[max_axes];
    std::size_t device_count = 0;
    player::device_status devices[max_devices];
    bool audio = false;
    double audio_latency_ms = 0;
    player::audio_clock_stats audio_clock;
    hal::audio_counters audio_card;
    bool timecode = false;
    player::chase_state chase = player::chase_state::waiting;
    player::timecode_stats chase_stats;
    std::uint64_t capture_overruns = 0;
};

#if defined(KR_HAVE_AUDIO)
using timecode_input = player::ltc_input;
#else
struct timecode_input {};
#endif

/// Fills `s` from the player (on the tick thread: no allocation, no waiting). `card`, `tc`:
/// the play's sound card and timecode input, when it follows one.
void take_snapshot(const player::player& p, const player::loop_stats& loop, status_snapshot& s,
                   const hal::audio_output* card, const timecode_input* tc = nullptr) noexcept;

/// The snapshot as JSON; `type` is "status" or "summary".
[[nodiscard]] nlohmann::ordered_json to_json(const status_snapshot& s, const player::player& p, const char* type);
/// The same with the rig's axis and device names (any player of the rig has them).
[[nodiscard]] nlohmann::ordered_json to_json(const status_snapshot& s, const std::vector<std::string>& axis_names,
                                             const std::vector<std::string>& device_names, const char* type);

} // namespace kr::cli
