// keyrig serve's commands, acted on (off the tick thread): each MQTT message is parsed
// (serve_command.hpp), checked against the library and the player's state, and becomes a play
// offered to the stage (serve_stage.hpp) or a command of the triggers (stop, e-stop, reset).
// Whatever is refused — a bad command, an unknown show, a play while e-stopped or busy — is
// answered on keyrig/NAME/error and changes nothing.
//
// A play during a play follows the busy policy: ignore (refused), restart (the current play
// stops with its ramp, then the new one starts), queue (it starts when the current one ends).
// A play `at` an instant (CLOCK_REALTIME seconds) starts on a tick at that instant (the stage
// moves the loop's grid onto it: serve_stage::align_to); one
// already late by more than `late_start_us` starts now at the show time it would have reached
// (through homing) rather than late.
//
// Players of a group stay together through positions (docs/mqtt.md, "Followers"): every player
// publishes where its play is on keyrig/NAME/position ten times a second, a sync master also on
// keyrig/group/G/position for each of its groups, and a player that follows group G slaves each
// of its plays' show time to the master's positions (group_follower.hpp).
//
// A show with audio plays its soundtrack on the serve's sound card (io.sound_for; the serve has
// one card, shared_sound_card) and its show time follows the card — and such a play, like a sync
// master's, publishes its positions for its groups: the sound is the clock the group keeps. A
// follower plays no soundtrack of its own (its show time is the master's).
//
// A point on keyrig/NAME/look_at aims the rig's live pan-tilts at it (look_at.hpp), for the
// point's time to live, through the player's envelope (player_core::aim).
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "kr/firmware/boards/linux/ha_discovery.hpp"
#include "kr/firmware/boards/linux/serve_command.hpp"
#include "kr/firmware/boards/linux/serve_stage.hpp"
#include "kr/firmware/player/group_follower.hpp"
#include "kr/formats/rig/show_library.hpp"

namespace kr::player {

enum class busy_policy { ignore, restart, queue };

struct serve_session_options {
    std::string name; ///< the player's name: its topics are keyrig/NAME/…
    busy_policy busy = busy_policy::ignore;
    core::micros late_start_us = 50'000;
    int rate_hz = 100;
    bool fixed_point = false;
    std::string ha_prefix = "homeassistant"; ///< Home Assistant's discovery prefix; "": no discovery
    std::string version;                     ///< keyrig's, for Home Assistant's device block
    std::vector<std::string> groups;         ///< the groups whose commands it takes
    bool sync_master = false;                ///< publishes its positions for its groups' followers
    std::string follow;                      ///< a group whose master's positions its plays follow
    /// Its show clock this many ppm fast (negative: slow), to rehearse followers against a
    /// master on a clock of its own (a sound card's). 0 in a real show; plays with sound follow
    /// the card instead.
    double drift_ppm = 0;
    core::micros audio_latency_us = 0; ///< the sound is heard this long after the card plays it
};

/// Where the current play was at one tick, from the tick thread (the loop's after-tick hook).
struct play_position {
    std::uint32_t play = 0;        ///< the stage's plays_taken() at that tick
    core::micros tick_at = 0;      ///< the tick's deadline, the loop's clock
    core::micros play_time_us = 0; ///< player::play_time_us()
    double show_time_s = 0;
    bool audio = false;  ///< the play's show time follows its sound card
    bool settled = true; ///< its clock is set: not a play with sound whose card has not locked yet
};

/// Where `p` (the stage's current player, play number `play`) is at the tick due at `tick_at`:
/// on the tick thread.
[[nodiscard]] play_position position_of(const player& p, std::uint32_t play, core::micros tick_at) noexcept;

/// Every topic a session with `options` takes messages from (subscribed at every connect): its
/// commands and its groups', Home Assistant's select and status (with discovery), the followed
/// group's positions, look_at.
[[nodiscard]] std::vector<std::string> serve_subscriptions(const serve_session_options& options);

/// What the session needs from outside: where answers go, the clocks, and how to reload.
struct serve_session_io {
    std::function<void(const std::string& topic, const std::string& payload, bool retain)> publish;
    std::function<double()> realtime_s;          ///< CLOCK_REALTIME, seconds
    std::function<core::micros()> loop_clock_us; ///< the tick loop's clock
    std::function<rig::show_library_result()> reload;
    /// The output that plays show `name`'s soundtrack (from `from_s`, `loops` times: 0 for ever)
    /// on the serve's card, null when the show has none or the serve plays no sound — or why it
    /// cannot (the play is refused). Unset: no play has sound.
    std::function<std::variant<std::unique_ptr<hal::audio_output>, std::string>(
        const std::string& name, const show::show_model& show, double from_s, std::uint32_t loops)>
        sound_for;
    /// A line for the log (keyrig serve: stderr), for what is worth telling but is no error:
    /// a cue that arrived too late to be kept. Unset: nothing is said.
    std::function<void(const std::string& line)> note;
};

/// CLOCK_REALTIME minus the loop's clock, in µs: CLOCK_REALTIME read between two reads of the
/// loop's clock, the tightest of up to 8 tries. Two clocks read back to back are apart by
/// whatever preempts the thread between the reads — on a busy machine tens of µs, in every
/// conversion between them (a cue's tick, a position's time).
[[nodiscard]] double realtime_minus_loop_us(const serve_session_io& io);

class serve_session {
public:
    serve_session(const rig::rig_model& rig, rig::show_library library, std::vector<output_sink*> sinks,
                  triggers& inputs, serve_stage& stage, serve_session_options options, serve_session_io io);

    /// One message from `topic`: a command, Home Assistant's select, or Home Assistant's status.
    void handle(const std::string& topic, const std::string& payload);
    /// Home Assistant's discovery configs and the selected show, retained (after every connect,
    /// and when Home Assistant says it is online). Nothing without discovery.
    void announce();
    /// Publishes `p` (keyrig/NAME/position; a sync master also keyrig/group/G/position), its
    /// tick moved onto CLOCK_REALTIME. Nothing when `p` is of a play the session has not seen
    /// taken yet (a hand-over in between: its show's name is not known here yet).
    void publish_position(const play_position& p);
    /// Points taken on keyrig/NAME/look_at (each aimed the rig's live pan-tilts).
    [[nodiscard]] std::uint64_t look_at_points() const noexcept { return m_look_at_points; }
    /// Positions taken in from the followed group.
    [[nodiscard]] std::uint64_t positions_in() const noexcept { return m_positions_in; }
    /// Offers the next queued play when the stage has room, and lets go of retired players.
    /// Call often (after every message, and a few times a second).
    void poll();

    /// The show of the stage's current player ("" before the first play).
    [[nodiscard]] const std::string& current_show() const noexcept { return m_current_show; }
    [[nodiscard]] const rig::show_library& library() const noexcept { return m_library; }
    [[nodiscard]] bool estopped() const noexcept { return m_estopped; }

private:
    void refuse(const std::string& topic, const std::string& payload, const std::string& pointer,
                const std::string& message);
    [[nodiscard]] bool busy() const noexcept;
    void take_position(const std::string& payload);
    void look_at(const std::string& topic, const std::string& payload);

    const rig::rig_model& m_rig;
    rig::show_library m_library;
    std::vector<output_sink*> m_sinks;
    triggers& m_inputs;
    serve_stage& m_stage;
    serve_session_options m_options;
    serve_session_io m_io;
    struct queued_play {
        serve_command command;
        std::string topic, payload; ///< where it came from, for a refusal
    };
    std::deque<queued_play> m_queue;   ///< plays not yet offered
    std::deque<std::string> m_offered; ///< shows offered, not yet taken by the stage
    std::uint32_t m_taken = 0;         ///< the stage's plays_taken() last seen
    std::string m_current_show;
    std::string m_selected; ///< Home Assistant's select: what a play without "show" plays
    ha_player m_ha;
    bool m_estopped = false;    ///< a commanded e-stop, until a commanded reset
    std::string m_follow_topic; ///< keyrig/group/G/position of --follow G ("" without)
    std::shared_ptr<group_positions> m_positions = std::make_shared<group_positions>();
    std::uint64_t m_positions_in = 0;
    std::string m_look_at_topic; ///< keyrig/NAME/look_at
    std::uint64_t m_look_at_points = 0;
    std::shared_ptr<live_aim_box> m_aims = std::make_shared<live_aim_box>();
};

} // namespace kr::player
