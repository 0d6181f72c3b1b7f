// The player's tick: one show through one rig, in the number type T the device computes in
// (double on a PC, Q16.16 on a microcontroller without an FPU). It owns no memory and names no
// file: the clip, the rig tables (rig_tables.hpp) and the state arrays are handed to it, so the
// same code runs in `keyrig play`/`keyrig sim` (player.hpp builds them from the show and rig
// files) and in the bare-metal image (firmware/boards/cortex_m, from `keyrig compile`'s tables).
//
// States (docs/player.md):
//
//   idle ──start──▶ homing ──at first frame──▶ playing ──end / stop──▶ stopping ──settled──▶ idle or done
//     any ──e-stop──▶ estop (latched) ──reset, line released──▶ idle
//     a device lost beyond its tolerance, policy "stop" ──▶ stopping ──settled──▶ fault
//
// Every tick: read the triggers, sample the show (or take the homing / safe targets), run each
// actuator axis through its safety envelope (core/motion/motion_limiter.hpp: clamp, speed,
// acceleration, never overshooting), map to device words (output_mapping.hpp) and publish one
// frame per device. tick() never blocks, allocates or waits on I/O; show time comes from the
// tick index, never from a running sum.
#pragma once

#include <cstdint>
#include <span>

#include "kr/core/motion/lookahead_ring.hpp"
#include "kr/core/motion/motion_limiter.hpp"
#include "kr/core/tracks/clip.hpp"
#include "kr/firmware/player/output_mapping.hpp"
#include "kr/firmware/player/output_sink.hpp"
#include "kr/firmware/player/play_timebase.hpp"
#include "kr/firmware/player/rig_tables.hpp"
#include "kr/firmware/player/triggers.hpp"

namespace kr::player {

enum class player_state : std::uint8_t { idle, homing, playing, stopping, estop, fault, done };
[[nodiscard]] const char* to_string(player_state s) noexcept;

/// Why the player left playing (or never got there).
enum class stop_reason : std::uint8_t { none, show_end, stop_input, requested, fault, estop };
[[nodiscard]] const char* to_string(stop_reason r) noexcept;

struct player_options {
    double from_s = 0;        ///< start offset into the show
    double speed = 1;         ///< playback speed scale, > 0
    int loops = 1;            ///< plays of the show; 0 = forever
    bool hold_at_end = false; ///< keep the last frame after the end instead of stopping
    /// Run the player in Q16.16 fixed point (Q3.29 rotations), as a microcontroller without an
    /// FPU does: the words are those the bare-metal image sends (PC players only).
    bool fixed_point = false;
    /// Sample the show through its certified fits (false: the exact paths only, as firmware
    /// built from `keyrig compile --no-fits` tables does).
    bool fits = true;
};

/// One actuator axis, as the tick leaves it.
template <typename T>
struct axis_state {
    core::motion_limiter<T> limiter;
    bool known = false;         ///< the position is known (a safe pose, or driven before)
    T target{};                 ///< what the show (or homing / the stop) asks this tick
    T floor{}, ceiling{};       ///< the lowest and highest target over its look-ahead, this tick
    mapped_register<T> written; ///< the last words written
};

/// One output's digital side (lines and coils).
template <typename T>
struct output_state {
    digital_output_state<T> digital;
    T value{};          ///< what the show asks of a line or coil this tick
    bool level = false; ///< the level written last
    // A live pan-tilt's aim (player_core::aim).
    core::quat<core::unit_t<T>> aim{};
    core::micros aim_until = 0;
    std::int32_t blended_ticks = 0; ///< how far the aim is blended in: 0 (the show) … its blend in ticks
};

/// How the player watches one device's frames to notice it is lost.
struct device_watch {
    std::uint64_t written = 0;
    std::uint64_t published = 0;
    core::micros last_progress = 0;
    bool lost = false;
    std::uint32_t losses = 0;
};

/// The arrays the player works in, one entry per clip track, axis, output and device.
template <typename T>
struct player_memory {
    std::span<core::track_cursor> cursors;
    std::span<core::channel_sample<T>> samples;
    std::span<axis_state<T>> axes;
    std::span<output_state<T>> outputs;
    std::span<device_watch> devices;
    /// One ring per axis, then one per output (axes + outputs), and their storage:
    /// lookahead_slots(rig) entries.
    std::span<core::lookahead_ring<T>> lookahead;
    std::span<T> lookahead_storage;
};

template <typename T>
class player_core {
public:
    /// `sinks`: one per rig device, in the rig's order (null for a device with no outputs);
    /// `show_end`: the show's last key time. The tables must match the clip (track indices) and
    /// the memory their sizes.
    player_core(core::clip_view<T> clip, core::micros show_end, const rig_tables<T>& rig, player_memory<T> memory,
                std::span<output_sink* const> sinks, triggers& inputs, const player_options& options) noexcept;

    /// Tick number `k` (k = 0, 1, 2, … at start + k·period; skipped numbers are missed ticks),
    /// at time `now` on the player's clock.
    void tick(std::int64_t k, core::micros now) noexcept;

    /// Starts now as if the start input fired (idle only). Without a start input the player
    /// starts by itself on its first tick.
    void request_start() noexcept { m_start_requested = true; }
    /// The play that starts next shows its first frame at tick `k` (a cue at an instant): it
    /// homes first and holds the first frame until then. A cue that homing has not reached by
    /// its tick, or one already past, keeps its time all the same — the show runs from where it
    /// is at that tick, and the envelope brings the axes to it (as to a relocation). Idle only.
    void cue_at(std::int64_t k) noexcept {
        m_cue_k = k;
        m_cued = true;
    }
    /// A stop from outside (a signal, the end of --duration): ramps to the safe pose, then done.
    void request_stop() noexcept { m_stop_requested = true; }
    /// Parks the rig (idle, before any play: keyrig serve at its start): on the next tick every
    /// line and coil gets its safe level and every axis with a safe pose its safe pose, once —
    /// so the devices start from a pose the player knows rather than whatever they held. A
    /// parked player never starts a play (an e-stop still trips it).
    void park() noexcept {
        m_park_pending = true;
        m_parked = true;
    }
    /// Axis i is at `position` (known): homing starts from there. Idle only (before a play).
    void place_axis(std::size_t i, T position) noexcept {
        m_memory.axes[i].limiter.reset(position);
        m_memory.axes[i].known = true;
    }
    /// Live pan-tilt output `output` aims at `orientation` (the head's, in the rig's axes) until
    /// `until` on the player's clock, while playing: blended in over the output's blend time
    /// instead of the show's channel, through the envelope, and back to the show over the same
    /// time after `until`. A new aim replaces the last. Not a live pan-tilt: ignored.
    void aim(std::size_t output, core::quat<core::unit_t<T>> orientation, core::micros until) noexcept {
        if (output < m_rig.outputs.size() && m_rig.outputs[output].live) {
            m_memory.outputs[output].aim = orientation;
            m_memory.outputs[output].aim_until = until;
        }
    }
    /// Show time from `timebase` instead of the tick index (null: the tick index at --speed).
    /// It must outlive the player; set it before the play starts.
    void set_timebase(const play_timebase* timebase) noexcept { m_timebase = timebase; }

    [[nodiscard]] player_state state() const noexcept { return m_state; }
    /// The tick the current play's first frame is shown at (playing and after).
    [[nodiscard]] std::int64_t play_first_tick() const noexcept { return m_play_k0; }
    [[nodiscard]] stop_reason reason() const noexcept { return m_reason; }
    [[nodiscard]] bool finished() const noexcept {
        return m_state == player_state::done || m_state == player_state::fault;
    }
    /// Show time of the last tick.
    [[nodiscard]] core::micros show_us() const noexcept { return m_show_us; }
    /// Where the last tick was in the play as it was started: --from plus the show time elapsed
    /// since its first frame, before loops wrap it (what players that follow one another compare).
    [[nodiscard]] core::micros play_time_us() const noexcept { return m_from_us + m_elapsed_us; }
    /// Show time of the samples taken last (while playing, the look-ahead's newest tick).
    [[nodiscard]] core::micros sampled_us() const noexcept { return m_sampled_us; }
    [[nodiscard]] std::span<const core::channel_sample<T>> samples() const noexcept { return m_memory.samples; }
    [[nodiscard]] std::uint32_t plays_completed() const noexcept { return m_plays; }
    /// Playing ticks that sampled the whole look-ahead at once (a play under an outside clock,
    /// or after the clock jumped): every other playing tick samples one tick ahead, the play's
    /// first look-ahead having been sampled while homing.
    [[nodiscard]] std::uint32_t lookahead_primes() const noexcept { return m_lookahead_primes; }
    [[nodiscard]] bool estop_tripped() const noexcept { return m_estop_trips > 0; }

    [[nodiscard]] const rig_tables<T>& rig() const noexcept { return m_rig; }
    [[nodiscard]] const axis_state<T>& axis(std::size_t i) const noexcept { return m_memory.axes[i]; }
    [[nodiscard]] const output_state<T>& output(std::size_t i) const noexcept { return m_memory.outputs[i]; }
    [[nodiscard]] const device_watch& device(std::size_t i) const noexcept { return m_memory.devices[i]; }
    [[nodiscard]] output_sink* sink(std::size_t i) const noexcept { return i < m_sinks.size() ? m_sinks[i] : nullptr; }

    /// Releases every device once (lines released, Modbus closed). Not for the tick.
    void release_devices() noexcept;

private:
    struct show_timing {
        core::micros show_us = 0;
        core::micros elapsed = 0; ///< since the play's first frame, before loops
        bool ended = false;
        std::uint32_t plays = 0;
    };
    /// Where tick `j` of this play falls in the show (loops, --from, --speed).
    [[nodiscard]] show_timing playing_time(std::int64_t j) const noexcept;
    /// The targets of every axis and output at tick `j`, into the look-ahead `ahead` ticks from
    /// now (push: as the ring's newest entry, advancing it).
    void future_targets(std::int64_t j, std::size_t ahead, bool push) noexcept;
    void prime_lookahead(std::int64_t k) noexcept;
    void prefill_lookahead() noexcept;
    [[nodiscard]] bool prefill_complete() const noexcept;
    /// Look-ahead entries sampled a homing tick: the first playing tick then samples nothing
    /// ahead of time, and an uncued play waits at most horizon / 4 ticks for them.
    static constexpr std::size_t prefill_per_tick = 4;
    static constexpr std::size_t max_prefill_check_slots = 64;
    void hold_targets() noexcept; ///< the target stays: floor = ceiling = target
    void handle_inputs(core::micros now) noexcept;
    void watch_devices(core::micros now) noexcept;
    void enter_homing(core::micros now) noexcept;
    void enter_stopping(stop_reason why) noexcept;
    void enter_estop() noexcept;
    void sample_at(core::micros show_us) noexcept;
    /// The samples as targets, one call per axis and one per output (0 for outputs that are not
    /// digital), in the rig's order; `pan_now(axis)` is the pan the new pan continues from.
    template <typename PutAxis, typename PutOutput, typename PanNow>
    void route_samples(PutAxis put_axis, PutOutput put_output, PanNow pan_now) const noexcept;
    /// Targets from the samples (pan continuous relative to where the pan axis is now).
    void targets_from_samples() noexcept;
    void targets_safe(bool at_show_end) noexcept;
    void move_axes() noexcept;
    void apply_aims(core::micros now) noexcept;
    [[nodiscard]] bool axes_settled() const noexcept;
    void begin_frames() noexcept;
    void put_level(output_sink& sink, const output_entry<T>& o, bool level) noexcept;
    void put_words(output_sink& sink, const axis_entry<T>& a, const hal::modbus::encoded_words& w) noexcept;
    void write_outputs(core::micros now, bool digital_safe) noexcept;
    template <typename LevelOf, typename AxisWords>
    void write_frame(LevelOf level_of, AxisWords axis_words) noexcept;
    void write_estop_outputs() noexcept;
    void write_park_outputs() noexcept;
    void publish_all() noexcept;
    [[nodiscard]] mapped_register<T> map_axis(std::size_t axis) const noexcept;

    core::clip_view<T> m_clip;
    rig_tables<T> m_rig;
    player_memory<T> m_memory;
    std::span<output_sink* const> m_sinks;
    triggers& m_inputs;
    player_options m_options;
    std::int64_t m_rate_hz;
    T m_dt;
    std::int64_t m_whole_us_per_tick; ///< 10^6 / rate when that is whole, else 0
    bool m_unit_speed = true;         ///< m_options.speed == 1
    core::micros m_from_us = 0;
    core::micros m_end_us = 0;

    player_state m_state = player_state::idle;
    stop_reason m_reason = stop_reason::none;
    bool m_start_requested = false;
    bool m_stop_requested = false;
    bool m_started_once = false;
    bool m_primed = false;       ///< the look-ahead holds this play's coming targets
    std::size_t m_prefilled = 0; ///< while homing: the coming play's entries sampled
    std::uint32_t m_lookahead_primes = 0;
    bool m_stop_targets_pending = false; ///< the show ended last tick: the stop ramp's targets next
    std::int64_t m_play_k0 = 0;
    std::int64_t m_cue_k = 0; ///< with m_cued: the tick of the next play's first frame
    bool m_cued = false;
    bool m_parked = false;       ///< park(): never starts
    bool m_park_pending = false; ///< park(): the safe pose not written yet
    const play_timebase* m_timebase = nullptr;
    std::uint32_t m_timebase_generation = 0; ///< the timebase's generation the look-ahead was sampled in
    core::micros m_sampled_us = 0;
    core::micros m_show_us = 0;
    core::micros m_elapsed_us = 0;
    std::uint32_t m_plays = 0;
    std::uint32_t m_estop_trips = 0;
};

} // namespace kr::player
