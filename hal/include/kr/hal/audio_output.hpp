// A sound card playing the show's soundtrack, as the real-time side sees it: where playback is
// (which frame of the stream leaves the card at which monotonic time), and what went wrong.
// Feeding the card is the backend's own business — an I/O thread that decodes ahead and never
// makes the tick wait; the tick only reads the newest position, wait-free.
//
// The stream is the soundtrack as the play hears it, from the play's first frame: frame n is
// heard n / sample_rate seconds of show time after the play began (silence where the show has
// no audio). The show clock follows it (firmware/player/audio_clock.hpp).
#pragma once

#include <cstdint>

#include "kr/core/time.hpp"
#include "kr/hal/status.hpp"

namespace kr::hal {

/// One reading of the playback position.
struct audio_position {
    std::int64_t frame = 0;     ///< the stream frame being played out at `at` (written − queued)
    core::micros at = 0;        ///< when, on the monotonic clock (the driver's timestamp)
    std::uint64_t sequence = 0; ///< 1, 2, 3, … with every new reading; 0: no reading yet
};

struct audio_counters {
    std::uint64_t readings = 0;  ///< position readings published
    std::uint64_t underruns = 0; ///< times the card ran dry (the backend restarts it)
    std::uint64_t frames_written = 0;
    bool running = false; ///< started and not stopped
};

/// What a sound card plays: the stream's frames, made on the card's I/O thread (decoding ahead
/// of the card, never on the tick).
class audio_stream {
public:
    virtual ~audio_stream() = default;
    /// Frames [first, first + count) of the stream, interleaved, as floats in −1…1 (silence where
    /// there is no sound). Returns false if the source failed (the card then plays silence).
    virtual bool fill(std::int64_t first, float* out, std::uint32_t count) noexcept = 0;
    [[nodiscard]] virtual std::uint32_t channels() const noexcept = 0;
    [[nodiscard]] virtual std::uint32_t sample_rate() const noexcept = 0;
};

class audio_output {
public:
    virtual ~audio_output() = default;

    /// Starts playing the stream from its first frame. Does not block on the card.
    [[nodiscard]] status start() noexcept { return do_start(); }
    /// Stops playing (what is queued is dropped). Does not block on the card.
    void stop() noexcept { do_stop(); }
    /// The newest position reading (sequence 0 before the first). Wait-free.
    [[nodiscard]] audio_position position() const noexcept { return do_position(); }
    [[nodiscard]] audio_counters counters() const noexcept { return do_counters(); }
    /// Frames per second of the stream as the card plays them (nominally).
    [[nodiscard]] std::uint32_t sample_rate() const noexcept { return do_sample_rate(); }

private:
    virtual status do_start() noexcept = 0;
    virtual void do_stop() noexcept = 0;
    virtual audio_position do_position() const noexcept = 0;
    virtual audio_counters do_counters() const noexcept = 0;
    virtual std::uint32_t do_sample_rate() const noexcept = 0;
};

} // namespace kr::hal
