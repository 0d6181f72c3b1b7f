// The player: one show through one rig, a tick at a time. States (docs/player.md):
//
//   idle ──start──▶ homing ──at first frame──▶ playing ──end / stop──▶ stopping ──settled──▶ idle or done
//     any ──e-stop──▶ estop (latched) ──reset, line released──▶ idle
//     a device lost beyond its tolerance, policy "stop" ──▶ stopping ──settled──▶ fault
//
// Every tick: read the triggers, sample the show (or take the homing / safe targets), run each
// actuator axis through its safety envelope (core/motion/motion_limiter.hpp: clamp, speed,
// acceleration, never overshooting), map to device words (rig/output_mapping.hpp) and publish
// one frame per device. tick() never blocks, allocates or waits on I/O; show time comes from the
// tick index, never from a running sum.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "kr/core/motion/motion_limiter.hpp"
#include "kr/firmware/player/output_mapping.hpp"
#include "kr/firmware/player/output_sink.hpp"
#include "kr/firmware/player/triggers.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_model.hpp"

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
};

/// One actuator axis's report: where it is and how often its envelope bit.
struct axis_status {
    double position = 0; ///< channel units, after the envelope
    double velocity = 0;
    core::limit_counters limits;
};

/// What one axis did this tick, for traces: asked, after the envelope, sent.
struct axis_detail {
    double target = 0;       ///< what the show (or homing / the stop) asked, channel units
    double position = 0;     ///< after the safety envelope
    double device_value = 0; ///< the value the device was sent (decoded from its words)
    std::size_t output = 0;  ///< index of the rig output it belongs to
};

/// A line or coil this tick.
struct digital_detail {
    double value = 0; ///< what the show asked
    bool level = false;
};

struct device_status {
    sink_counters frames;
    bool lost = false;        ///< no frame written for longer than its tolerance
    std::uint32_t losses = 0; ///< times it was lost
};

class player {
public:
    /// `sinks`: one per rig device, in the rig's order (null for a device with no outputs).
    /// Lines of a device are numbered in the order of line_outputs(). The show and rig must
    /// have passed check_rig_against_show; rate_hz is the tick rate.
    player(const show::show_model& show, const rig::rig_model& rig, std::vector<output_sink*> sinks, triggers& inputs,
           const player_options& options, int rate_hz);

    /// The line outputs of `device`, in the order their sink numbers them.
    [[nodiscard]] static std::vector<unsigned> line_offsets(const rig::rig_model& rig, const std::string& device);

    /// Tick number `k` (k = 0, 1, 2, … at start + k·period; skipped numbers are missed ticks),
    /// at time `now` on the player's clock.
    void tick(std::int64_t k, core::micros now) noexcept;

    /// Starts now as if the start input fired (idle only). Without a start input the player
    /// starts by itself on its first tick.
    void request_start() noexcept { m_start_requested = true; }
    /// A stop from outside (a signal, the end of --duration): ramps to the safe pose, then done.
    void request_stop() noexcept { m_stop_requested = true; }

    [[nodiscard]] player_state state() const noexcept { return m_state; }
    [[nodiscard]] stop_reason reason() const noexcept { return m_reason; }
    [[nodiscard]] bool finished() const noexcept {
        return m_state == player_state::done || m_state == player_state::fault;
    }
    /// Show time of the last tick, seconds.
    [[nodiscard]] double show_time() const noexcept { return static_cast<double>(m_show_us) * 1e-6; }
    [[nodiscard]] std::uint32_t plays_completed() const noexcept { return m_plays; }
    [[nodiscard]] bool estop_tripped() const noexcept { return m_estop_trips > 0; }

    [[nodiscard]] const std::vector<std::string>& axis_names() const noexcept { return m_axis_names; }
    // Indices below axis_names().size() and output_count(): anything else is a caller's bug.
    [[nodiscard]] axis_status axis(std::size_t i) const noexcept;
    [[nodiscard]] axis_detail detail(std::size_t axis) const noexcept;
    [[nodiscard]] digital_detail digital(std::size_t output) const noexcept;
    [[nodiscard]] std::size_t output_count() const noexcept { return m_outputs.size(); }
    /// The axes of rig output `output`: [first, first + count).
    [[nodiscard]] std::pair<std::size_t, std::size_t> axes_of(std::size_t output) const noexcept {
        return {m_outputs[output].first_axis, m_outputs[output].axis_count};
    }
    [[nodiscard]] const std::vector<std::string>& device_names() const noexcept { return m_device_names; }
    [[nodiscard]] device_status device(std::size_t i) const noexcept;

    /// Releases every device (lines released, Modbus closed). Not for the tick.
    void release_devices() noexcept;

private:
    struct axis_binding {
        std::size_t output = 0;
        const rig::register_target* target = nullptr;
        core::motion_limiter<double> limiter;
        bool known = false; ///< the position is known (a safe pose, or driven before)
        double target_value = 0;
        mapped_register written; ///< the last words written
    };
    struct output_binding {
        const rig::output_model* model = nullptr;
        std::size_t track = 0;
        std::size_t sink = 0;
        std::size_t first_axis = 0;
        std::size_t axis_count = 0;
        std::size_t line_index = 0;
        digital_output_state digital;
        double digital_value = 0; ///< what the show asks of a line or coil this tick
        bool level = false;       ///< the level written last
    };
    struct device_watch {
        std::uint64_t written = 0;
        std::uint64_t published = 0;
        core::micros last_progress = 0;
        core::micros tolerance = 0;
        rig::fault_policy policy = rig::fault_policy::stop_all;
        bool lost = false;
        std::uint32_t losses = 0;
    };

    [[nodiscard]] core::micros tick_offset(std::int64_t ticks) const noexcept;
    void handle_inputs(std::int64_t k, core::micros now) noexcept;
    void watch_devices(core::micros now) noexcept;
    void enter_homing(std::int64_t k, core::micros now) noexcept;
    void enter_stopping(stop_reason why) noexcept;
    void enter_estop() noexcept;
    void sample_at(core::micros show_us) noexcept;
    /// Targets from the samples (pan continuous relative to where the pan axis is now).
    void targets_from_samples() noexcept;
    void targets_safe() noexcept;
    void move_axes() noexcept;
    [[nodiscard]] bool axes_settled() const noexcept;
    void begin_frames() noexcept;
    static void put_level(output_sink& sink, const output_binding& o) noexcept;
    static void put_words(output_sink& sink, const axis_binding& a) noexcept;
    static bool is_digital(const output_binding& o) noexcept;
    void write_outputs(core::micros now, bool digital_safe) noexcept;
    void write_estop_outputs() noexcept;
    void publish_all() noexcept;
    [[nodiscard]] mapped_register map_axis(const axis_binding& a) const noexcept;

    show::clip_storage<double> m_clip;
    core::clip_view<double> m_view;
    std::vector<core::track_cursor> m_cursors;
    std::vector<core::channel_sample<double>> m_samples;
    std::vector<output_binding> m_outputs;
    std::vector<axis_binding> m_axes;
    std::vector<std::string> m_axis_names;
    std::vector<output_sink*> m_sinks;
    std::vector<std::string> m_device_names;
    std::vector<device_watch> m_watch;
    triggers& m_inputs;
    player_options m_options;
    std::int64_t m_rate_hz;
    double m_dt;
    core::micros m_from_us = 0;
    core::micros m_end_us = 0;

    player_state m_state = player_state::idle;
    stop_reason m_reason = stop_reason::none;
    bool m_start_requested = false;
    bool m_stop_requested = false;
    bool m_started_once = false;
    bool m_fault_pending = false;
    std::int64_t m_play_k0 = 0;
    core::micros m_show_us = 0;
    std::uint32_t m_plays = 0;
    std::uint32_t m_estop_trips = 0;
};

} // namespace kr::player
