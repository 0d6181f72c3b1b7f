// The player on a PC: one show through one rig, as `keyrig play` and `keyrig sim` run it. It
// builds the clip and the rig tables from the loaded files (rig_tables_builder.hpp), owns the
// memory, and runs the one player tick (player_core.hpp) — in double, or with
// player_options::fixed_point in Q16.16 as the bare-metal image does — behind a report API in
// double for status lines, traces and tests. States and guarantees: player_core.hpp and
// docs/player.md.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "kr/firmware/player/audio_clock.hpp"
#include "kr/firmware/player/outside_clock.hpp"
#include "kr/firmware/player/player_core.hpp"
#include "kr/firmware/player/tick_target.hpp"
#include "kr/firmware/player/triggers.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/formats/show/show_model.hpp"
#include "kr/hal/newest_frame_mailbox.hpp"

namespace kr::player {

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

/// Aims for a rig's live pan-tilt outputs (keyrig serve's look_at), handed to the tick through
/// a mailbox (the newest wins): for each output that `aimed`, the head's orientation in the
/// rig's axes, until `until` on the player's clock.
struct live_aims {
    static constexpr std::size_t capacity = 8;
    struct aim {
        bool aimed = false;
        std::size_t output = 0; ///< index of the rig output
        double w = 1, x = 0, y = 0, z = 0;
        core::micros until = 0;
    };
    std::array<aim, capacity> aims{};
};
using live_aim_box = hal::newest_frame_mailbox<live_aims>;

template <typename T>
struct player_engine;

class player final : public tick_target {
public:
    /// `sinks`: one per rig device, in the rig's order (null for a device with no outputs).
    /// Lines of a device are numbered in the order of line_offsets(). The show and rig must
    /// have passed check_rig_against_show; rate_hz is the tick rate.
    /// With options.fixed_point the rig should build without problems in fixed point
    /// (build_rig_tables<q16_16>); values it cannot hold are saturated.
    player(const show::show_model& show, const rig::rig_model& rig, std::vector<output_sink*> sinks, triggers& inputs,
           const player_options& options, int rate_hz);
    ~player() override;
    player(const player&) = delete;
    player& operator=(const player&) = delete;

    /// The line outputs of `device`, in the order their sink numbers them.
    [[nodiscard]] static std::vector<unsigned> line_offsets(const rig::rig_model& rig, const std::string& device);

    /// Tick number `k` (k = 0, 1, 2, … at start + k·period; skipped numbers are missed ticks),
    /// at time `now` on the player's clock.
    void tick(std::int64_t k, core::micros now) noexcept override;

    /// Starts now as if the start input fired (idle only). Without a start input the player
    /// starts by itself on its first tick.
    void request_start() noexcept;
    /// player_core::park(): the safe pose written once on the next tick; this player never starts.
    void park() noexcept;
    /// The next play's first frame is at tick `k` (player_core::cue_at: homing first, then the
    /// first frame held until the cue; a cue missed or past keeps its time). Idle only.
    void cue_at(std::int64_t k) noexcept;
    /// A stop from outside (a signal, the end of --duration): ramps to the safe pose, then done.
    void request_stop() noexcept override;
    /// Locks show time to `card`, which plays the show's soundtrack stream (soundtrack_stream):
    /// started when a play begins, stopped when it ends; the show clock follows its position
    /// (audio_clock.hpp). `card` must outlive the player. Call before the first tick.
    void follow_audio(hal::audio_output& card, const audio_clock_options& options);
    /// As above, the player owning the card's output (keyrig serve: a play's own output on the
    /// serve's one card, shared_sound_card).
    void follow_audio(std::unique_ptr<hal::audio_output> card, const audio_clock_options& options);
    /// Show time from `clock` (timecode): asked every playing tick, and the play stops when it
    /// ends. `clock` must outlive the player. Call before the first tick.
    void follow_clock(outside_clock& clock);
    /// As above, the player owning the clock (keyrig serve's follower of a group: a clock per play).
    void follow_clock(std::unique_ptr<outside_clock> clock);
    /// Takes the aims of its live pan-tilts from `box` every playing tick (player_core::aim).
    void take_aims_from(std::shared_ptr<live_aim_box> box) noexcept { m_aims = std::move(box); }
    /// The audio clock, when following audio (else null).
    [[nodiscard]] const audio_clock* audio() const noexcept { return m_audio.get(); }

    [[nodiscard]] player_state state() const noexcept;
    [[nodiscard]] stop_reason reason() const noexcept;
    [[nodiscard]] bool finished() const noexcept override;
    /// Every axis starts where `previous` (a player of the same rig, done with) left it: the
    /// next play homes from there. Before the first tick.
    void start_where(const player& previous) noexcept;
    /// Show time of the last tick, seconds.
    [[nodiscard]] double show_time() const noexcept;
    /// Where the last tick was in the play as started (--from plus the time since its first
    /// frame, before loops wrap), µs: what a follower compares with its master.
    [[nodiscard]] core::micros play_time_us() const noexcept;
    /// The tick (the player's numbering) at which the current play showed its first frame.
    [[nodiscard]] std::int64_t play_first_tick() const noexcept;
    [[nodiscard]] std::uint32_t plays_completed() const noexcept;
    /// player_core::lookahead_primes(): playing ticks that sampled the whole look-ahead at once.
    [[nodiscard]] std::uint32_t lookahead_primes() const noexcept;
    [[nodiscard]] bool estop_tripped() const noexcept;
    /// The words written last to axis `axis` (what its device was sent).
    [[nodiscard]] hal::modbus::encoded_words words(std::size_t axis) const noexcept;

    [[nodiscard]] const std::vector<std::string>& axis_names() const noexcept { return m_axis_names; }
    // Indices below axis_names().size() and output_count(): anything else is a caller's bug.
    [[nodiscard]] axis_status axis(std::size_t i) const noexcept;
    [[nodiscard]] axis_detail detail(std::size_t axis) const noexcept;
    [[nodiscard]] digital_detail digital(std::size_t output) const noexcept;
    [[nodiscard]] std::size_t output_count() const noexcept { return m_axes_of.size(); }
    /// The axes of rig output `output`: [first, first + count).
    [[nodiscard]] std::pair<std::size_t, std::size_t> axes_of(std::size_t output) const noexcept {
        return m_axes_of[output];
    }
    [[nodiscard]] const std::vector<std::string>& device_names() const noexcept { return m_device_names; }
    [[nodiscard]] device_status device(std::size_t i) const noexcept;

    /// Releases every device (lines released, Modbus closed). Not for the tick.
    void release_devices() noexcept;

private:
    std::variant<std::unique_ptr<player_engine<double>>, std::unique_ptr<player_engine<core::q16_16>>> m_engine;
    std::vector<std::string> m_axis_names;
    std::vector<std::string> m_device_names;
    std::vector<std::pair<std::size_t, std::size_t>> m_axes_of;
    hal::audio_output* m_card = nullptr;
    std::unique_ptr<hal::audio_output> m_owned_card; // before m_audio, which reads it
    outside_clock* m_clock = nullptr;
    std::unique_ptr<outside_clock> m_owned_clock;
    std::shared_ptr<live_aim_box> m_aims;
    std::unique_ptr<audio_clock> m_audio;
    bool m_card_playing = false;
};

} // namespace kr::player
