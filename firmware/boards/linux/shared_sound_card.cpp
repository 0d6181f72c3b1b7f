#include "kr/firmware/boards/linux/shared_sound_card.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

namespace kr::player {

// A play's view of the card: its start and stop are the card's, with its soundtrack loaded;
// its position is the card's while its soundtrack is the one loaded (else no reading at all,
// so a play never sees another's position).
class shared_sound_card::play_output final : public hal::audio_output {
public:
    play_output(shared_sound_card& share, std::unique_ptr<hal::audio_stream> soundtrack) noexcept
        : m_share(share), m_soundtrack(std::move(soundtrack)) {}
    ~play_output() override { m_share.unload(m_soundtrack.get()); }
    play_output(const play_output&) = delete;
    play_output& operator=(const play_output&) = delete;

private:
    [[nodiscard]] bool mine() const noexcept { return m_share.loaded(m_soundtrack.get()); }
    hal::status do_start() noexcept override {
        m_share.load(m_soundtrack.get());
        return m_share.m_card->start();
    }
    void do_stop() noexcept override {
        if (mine()) {
            m_share.m_card->stop();
        }
    }
    hal::audio_position do_position() const noexcept override {
        return mine() ? m_share.m_card->position() : hal::audio_position{};
    }
    hal::audio_counters do_counters() const noexcept override {
        hal::audio_counters c = m_share.m_card->counters();
        c.running = c.running && mine();
        return c;
    }
    std::uint32_t do_sample_rate() const noexcept override { return m_share.m_card->sample_rate(); }

    shared_sound_card& m_share;
    std::unique_ptr<hal::audio_stream> m_soundtrack;
};

std::unique_ptr<hal::audio_output> shared_sound_card::output_for(std::unique_ptr<hal::audio_stream> soundtrack) {
    return std::make_unique<play_output>(*this, std::move(soundtrack));
}

bool shared_sound_card::fill(std::int64_t first, float* out, std::uint32_t count) noexcept {
    // Announce the soundtrack before reading it, then check it is still the loaded one: an
    // unload() that came in between sees the announcement and waits for the fill to end.
    hal::audio_stream* s = m_loaded.load();
    while (true) {
        m_reading.store(s);
        hal::audio_stream* again = m_loaded.load();
        if (again == s) {
            break;
        }
        s = again;
    }
    bool ok = true;
    if (s != nullptr) {
        ok = s->fill(first, out, count);
    } else {
        std::fill(out, out + static_cast<std::size_t>(count) * m_channels, 0.0f);
        m_silent_fills.fetch_add(1);
    }
    m_reading.store(nullptr);
    return ok;
}

void shared_sound_card::unload(const hal::audio_stream* s) noexcept {
    hal::audio_stream* expected = const_cast<hal::audio_stream*>(s);
    (void)m_loaded.compare_exchange_strong(expected, nullptr);
    while (m_reading.load() == s) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
}

} // namespace kr::player
