// The show's soundtrack as a play hears it: stream frame n is the audio at show time
// from + n / rate — looped with the show (each play starts again at `from`), silence where the
// audio file has no sound (before its offset, after its end, after the last play). This is
// what the sound card plays and what the show clock follows.
#pragma once

#include <cstdint>
#include <vector>

#include "kr/formats/audio/audio_file.hpp"
#include "kr/hal/audio_output.hpp"

namespace kr::formats {

class soundtrack_stream final : public hal::audio_stream {
public:
    /// `offset_s`: show time of the file's first frame; the play runs from `from_s` to `end_s`
    /// `loops` times (0: for ever).
    soundtrack_stream(audio_file file, double offset_s, double from_s, double end_s, std::uint32_t loops);

    bool fill(std::int64_t first, float* out, std::uint32_t count) noexcept override;
    [[nodiscard]] std::uint32_t channels() const noexcept override {
        return static_cast<std::uint32_t>(m_file.info().channels);
    }
    [[nodiscard]] std::uint32_t sample_rate() const noexcept override {
        return static_cast<std::uint32_t>(m_file.info().sample_rate);
    }

private:
    audio_file m_file;
    std::int64_t m_offset; ///< frames: show time of the file's frame 0
    std::int64_t m_from;   ///< frames
    std::int64_t m_length; ///< frames of one play
    std::uint32_t m_loops;
    std::int64_t m_next_file_frame = 0; ///< where the file's read position is
};

} // namespace kr::formats
