// SMPTE linear timecode (LTC) read from audio samples, with libltc (Debian's libltc-dev 1.3):
// each decoded frame with the sample it began at (libltc's off_start — the frame's own position
// in the stream, not when it was decoded) and its time in seconds at the given frame rate.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace kr::formats {

/// 24, 25, 29.97 drop-frame (SMPTE 12M: frames 0 and 1 skipped each minute but every tenth) or 30.
struct timecode_rate {
    int nominal = 25;        ///< frames per second as counted (30 for 29.97df)
    bool drop_frame = false; ///< 29.97df: 30 counted, 30000/1001 per second
    [[nodiscard]] double frames_per_second() const { return drop_frame ? 30000.0 / 1001.0 : nominal; }
};

/// "24", "25", "29.97df" (or "29.97"), "30"; nothing for anything else.
[[nodiscard]] std::optional<timecode_rate> parse_timecode_rate(const std::string& text);
/// "HH:MM:SS:FF" (or ";FF" for drop-frame) as seconds at `rate`; nothing if malformed.
[[nodiscard]] std::optional<double> parse_timecode(const std::string& text, const timecode_rate& rate);
/// Seconds of HH:MM:SS:FF at `rate` (drop-frame counted as SMPTE 12M numbers it).
[[nodiscard]] double timecode_seconds(int hours, int minutes, int seconds, int frames, const timecode_rate& rate);

struct ltc_frame {
    std::int64_t first_sample = 0; ///< the stream sample the frame began at
    double seconds = 0;            ///< its timecode
    bool reverse = false;          ///< played backwards
};

class ltc_reader {
public:
    ltc_reader(double sample_rate, const timecode_rate& rate);
    ~ltc_reader();
    ltc_reader(const ltc_reader&) = delete;
    ltc_reader& operator=(const ltc_reader&) = delete;

    /// The next `count` samples of the stream (−1…1), which begin at stream sample `first`;
    /// returns the frames they completed.
    std::vector<ltc_frame> read(std::span<const float> samples, std::int64_t first);

private:
    void* m_decoder;
    timecode_rate m_rate;
};

} // namespace kr::formats
