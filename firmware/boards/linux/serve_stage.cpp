#include "kr/firmware/boards/linux/serve_stage.hpp"

#include "kr/firmware/player/tick_loop.hpp"

namespace kr::player {

serve_stage::~serve_stage() {
    delete m_offered.exchange(nullptr);
    delete m_retired.exchange(nullptr);
}

bool serve_stage::offer(std::unique_ptr<player> next, std::optional<core::micros> cue) noexcept {
    auto o = std::make_unique<play_offer>(play_offer{std::move(next), cue});
    play_offer* expected = nullptr;
    if (!m_offered.compare_exchange_strong(expected, o.get())) {
        return false;
    }
    (void)o.release();
    return true;
}

void serve_stage::park(std::unique_ptr<player> parked) noexcept {
    m_current = std::move(parked);
    m_current->park();
    m_first_tick = 0;
}

std::unique_ptr<player> serve_stage::take_retired() noexcept {
    std::unique_ptr<play_offer> o(m_retired.exchange(nullptr));
    return o ? std::move(o->next) : nullptr;
}

void serve_stage::tick(std::int64_t k, core::micros now) noexcept {
    const player_state s = m_current ? m_current->state() : player_state::idle;
    const bool free = !m_current || s == player_state::idle || s == player_state::done;
    // The hand-over waits for the retired slot too: the tick thread never destroys a player.
    if (free && !m_quit && m_offered.load() != nullptr && m_retired.load() == nullptr) {
        play_offer* o = m_offered.exchange(nullptr);
        if (m_current) {
            o->next->start_where(*m_current);
        }
        // The offer's box carries the old player back (no allocation on the tick thread).
        std::unique_ptr<player> next = std::move(o->next);
        if (o->cue) {
            // The tick the loop will put on the cue (it aligns after this tick), in the new
            // player's numbering, which starts at this tick.
            next->cue_at(aligned_tick(k, now, *o->cue, m_period) - k);
            m_align = *o->cue > 0 ? *o->cue : 0;
        }
        next->request_start(); // homing from this tick on
        o->next = std::move(m_current);
        o->cue.reset();
        m_retired.store(o); // from here the box is the command thread's
        m_current = std::move(next);
        m_first_tick = k;
        m_taken.fetch_add(1);
    }
    if (m_current) {
        m_current->tick(k - m_first_tick, now);
    }
    m_state.store(m_current ? m_current->state() : player_state::idle);
}

core::micros serve_stage::align_to() noexcept {
    const core::micros at = m_align;
    m_align = 0;
    return at;
}

bool serve_stage::finished() const noexcept { return m_quit && (!m_current || m_current->finished()); }

void serve_stage::request_stop() noexcept {
    m_quit = true;
    if (m_current) {
        m_current->request_stop();
    }
}

} // namespace kr::player
