// A show's soundtrack, read through libsndfile (Debian's 1.2: WAV, AIFF, FLAC, Ogg Vorbis and
// Opus, MP3): what it is (length, rate, channels) and its samples, decoded as floats.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "kr/formats/json/diagnostic.hpp"
#include "kr/formats/show/show_model.hpp"

namespace kr::formats {

struct audio_info {
    std::int64_t frames = 0; ///< samples per channel
    int sample_rate = 0;     ///< Hz
    int channels = 0;
    std::string format; ///< e.g. "WAV, 16-bit PCM"

    [[nodiscard]] double seconds() const { return sample_rate > 0 ? static_cast<double>(frames) / sample_rate : 0; }
};

/// An open audio file (libsndfile's SNDFILE, closed with the object).
class audio_file {
public:
    /// Opens `path`; on failure the reason, in words (no file, not audio, …).
    static std::variant<audio_file, std::string> open(const std::string& path);

    audio_file(audio_file&&) noexcept;
    audio_file& operator=(audio_file&&) noexcept;
    ~audio_file();

    [[nodiscard]] const audio_info& info() const noexcept { return m_info; }
    /// Up to `frames` frames, interleaved, into `out` (frames × channels floats in −1…1);
    /// returns the frames read (0 at the end). A decoding error ends the stream early: see error().
    std::int64_t read(float* out, std::int64_t frames) noexcept;
    /// Moves the next read to frame `frame` (from the start); false if the file cannot seek.
    bool seek(std::int64_t frame) noexcept;
    /// What went wrong in the last read, or empty.
    [[nodiscard]] std::string error() const;

private:
    struct handle;
    explicit audio_file(std::unique_ptr<handle> h, audio_info info) noexcept;
    std::unique_ptr<handle> m_handle;
    audio_info m_info;
};

/// The peak |sample| (0…1, over all channels) of each `step_s` of the file, from its start.
std::vector<float> peak_envelope(audio_file& file, double step_s);

/// Opens the show's audio and decodes it to the end, so that a file that is missing, is not
/// audio or is corrupt half-way is found before a show starts. A problem is a diagnostic at the
/// show's /audio/file.
std::variant<audio_info, diagnostic> check_show_audio(const show::audio_model& audio, const std::string& show_file);

/// check_show_audio, then the file opened again from its start for playing it: what play and
/// sim need before anything moves.
std::variant<audio_file, diagnostic> open_show_audio(const show::audio_model& audio, const std::string& show_file);

} // namespace kr::formats
