// What keyrig serve's one tick loop runs for as long as it serves: a player per play, each made
// off the tick thread (its show, its options) and handed over between two ticks once the one
// before it is idle — so the devices are never left without a tick, and a play never starts on
// top of another. The new player homes from where the last one left the axes. The players share
// the serve's triggers, so its commands (stop, e-stop, reset) reach whichever is current.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_target.hpp"

namespace kr::player {

class serve_stage final : public tick_target {
public:
    explicit serve_stage(int rate_hz) noexcept : m_period(core::tick_time(1, rate_hz > 0 ? rate_hz : 100)) {}

    /// Offers the next play: the stage takes it at the first tick at which the current player is
    /// idle (or done, or there is none) and starts it there. Uncued it homes, then plays; cued
    /// (`cue`: an instant on the loop's clock, µs) it homes at once and shows its first frame on
    /// a tick at the cue exactly — also a cue already past: the show is then where it would be
    /// by now (player::cue_at). False when an offer is already waiting.
    bool offer(std::unique_ptr<player> next, std::optional<core::micros> cue) noexcept;
    /// Before the loop starts: `parked` (a player of the rig, never started) parks the rig on the
    /// first tick — the safe pose, once (player::park) — and is the current player, the one the
    /// first play homes from, until then.
    void park(std::unique_ptr<player> parked) noexcept;
    /// Whether the last offer is still waiting to be taken.
    [[nodiscard]] bool offer_waiting() const noexcept { return m_offered.load() != nullptr; }
    /// A player the stage has replaced, for the caller to destroy off the tick thread; null if none.
    [[nodiscard]] std::unique_ptr<player> take_retired() noexcept;
    /// The current player's state (idle before the first play); any thread.
    [[nodiscard]] player_state state() const noexcept { return m_state.load(); }
    /// Plays taken over so far (the current one's number); any thread.
    [[nodiscard]] std::uint32_t plays_taken() const noexcept { return m_taken.load(); }
    /// The current player: on the tick thread only (the loop's after-tick hook), else null-safe
    /// reads race with the hand-over.
    [[nodiscard]] const player* current() const noexcept { return m_current.get(); }

    void tick(std::int64_t k, core::micros now) noexcept override;
    [[nodiscard]] bool finished() const noexcept override;
    void request_stop() noexcept override;
    /// A play taken over with a cue: the loop's grid falls on it (its first frame is that
    /// instant exactly, not up to a period later).
    [[nodiscard]] core::micros align_to() noexcept override;
    ~serve_stage() override;

private:
    struct play_offer {
        std::unique_ptr<player> next;
        std::optional<core::micros> cue;
    };
    core::micros m_period;
    std::unique_ptr<player> m_current;
    std::int64_t m_first_tick = 0; ///< the loop's tick at which the current player took over
    core::micros m_align = 0;      ///< for align_to(), once
    bool m_quit = false;
    std::atomic<play_offer*> m_offered{nullptr}; // made and owned by offer() until taken
    std::atomic<play_offer*> m_retired{nullptr}; // the replaced player, for take_retired()
    std::atomic<player_state> m_state{player_state::idle};
    std::atomic<std::uint32_t> m_taken{0};
};

} // namespace kr::player
