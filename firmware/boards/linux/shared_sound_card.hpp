// One sound card for a long-running player's successive plays (keyrig serve): the card is
// opened once, at start, over this object — the stream the card plays — and each play that has
// audio gets an audio_output of its own (output_for) that plays *its* soundtrack on that card.
// A play's start() loads its soundtrack into the card's stream and starts the card; its stop()
// stops the card. Plays follow one another (serve_stage: the next starts only when the one
// before is idle), so one soundtrack is loaded at a time.
//
// The card's I/O thread reads the loaded soundtrack while the tick thread may load another: a
// play's output, when it is destroyed (off the tick thread, after its play), waits until the
// card thread is no longer inside its soundtrack's fill() — a hazard pointer that the card
// thread sets around every fill — so a soundtrack is never freed under the card. Loading never
// waits: the tick only stores a pointer.
//
// Every soundtrack must have the card's channels and rate (the card was set up for them): the
// serve checks its shows against the card at start and on reload.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

#include "kr/hal/audio_output.hpp"

namespace kr::player {

class shared_sound_card final : public hal::audio_stream {
public:
    shared_sound_card(std::uint32_t channels, std::uint32_t sample_rate) noexcept
        : m_channels(channels), m_rate(sample_rate) {}
    shared_sound_card(const shared_sound_card&) = delete;
    shared_sound_card& operator=(const shared_sound_card&) = delete;

    /// The card that plays this stream (opened over it); before the first output_for().
    void attach(hal::audio_output& card) noexcept { m_card = &card; }
    /// One play's sound on the card: `soundtrack` (its channels and rate the card's) played from
    /// its frame 0 at the output's start(). The output must not outlive this object or the card.
    [[nodiscard]] std::unique_ptr<hal::audio_output> output_for(std::unique_ptr<hal::audio_stream> soundtrack);

    // The card thread's side: the loaded soundtrack's frames, silence when none is loaded.
    bool fill(std::int64_t first, float* out, std::uint32_t count) noexcept override;
    [[nodiscard]] std::uint32_t channels() const noexcept override { return m_channels; }
    [[nodiscard]] std::uint32_t sample_rate() const noexcept override { return m_rate; }

    /// Whether `s` is the loaded soundtrack.
    [[nodiscard]] bool loaded(const hal::audio_stream* s) const noexcept { return m_loaded.load() == s; }
    /// Fills of no soundtrack (silence) so far: the card ran between plays.
    [[nodiscard]] std::uint64_t silent_fills() const noexcept { return m_silent_fills.load(); }

private:
    class play_output;
    void load(hal::audio_stream* s) noexcept { m_loaded.store(s); }
    /// Unloads `s` if loaded, then waits until the card thread is out of its fill().
    void unload(const hal::audio_stream* s) noexcept;

    std::uint32_t m_channels;
    std::uint32_t m_rate;
    hal::audio_output* m_card = nullptr;
    std::atomic<hal::audio_stream*> m_loaded{nullptr};
    std::atomic<hal::audio_stream*> m_reading{nullptr}; ///< the card thread is inside its fill()
    std::atomic<std::uint64_t> m_silent_fills{0};
};

} // namespace kr::player
