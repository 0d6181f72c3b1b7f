#include "kr/formats/audio/ltc_reader.hpp"

#include <ltc.h>

#include <cmath>
#include <cstdio>

namespace kr::formats {

std::optional<timecode_rate> parse_timecode_rate(const std::string& text) {
    if (text == "24") {
        return timecode_rate{24, false};
    }
    if (text == "25") {
        return timecode_rate{25, false};
    }
    if (text == "29.97df" || text == "29.97") {
        return timecode_rate{30, true};
    }
    if (text == "30") {
        return timecode_rate{30, false};
    }
    return std::nullopt;
}

double timecode_seconds(int hours, int minutes, int seconds, int frames, const timecode_rate& rate) {
    if (!rate.drop_frame) {
        return hours * 3600.0 + minutes * 60.0 + seconds + static_cast<double>(frames) / rate.nominal;
    }
    // Drop-frame: the frame number counts 30 a second, less 2 at each minute but every tenth.
    const long total_minutes = 60L * hours + minutes;
    const long number =
        108000L * hours + 1800L * minutes + 30L * seconds + frames - 2 * (total_minutes - total_minutes / 10);
    return static_cast<double>(number) * 1001.0 / 30000.0;
}

std::optional<double> parse_timecode(const std::string& text, const timecode_rate& rate) {
    int h = 0, m = 0, s = 0, f = 0;
    char sep = ':';
    if (std::sscanf(text.c_str(), "%2d:%2d:%2d%c%2d", &h, &m, &s, &sep, &f) != 5 || (sep != ':' && sep != ';') ||
        h < 0 || h > 23 || m < 0 || m > 59 || s < 0 || s > 59 || f < 0 || f >= rate.nominal) {
        return std::nullopt;
    }
    return timecode_seconds(h, m, s, f, rate);
}

ltc_reader::ltc_reader(double sample_rate, const timecode_rate& rate)
    : m_decoder(ltc_decoder_create(static_cast<int>(std::lround(sample_rate / rate.frames_per_second())), 32)),
      m_rate(rate) {}

ltc_reader::~ltc_reader() { ltc_decoder_free(static_cast<LTCDecoder*>(m_decoder)); }

std::vector<ltc_frame> ltc_reader::read(std::span<const float> samples, std::int64_t first) {
    auto* d = static_cast<LTCDecoder*>(m_decoder);
    // libltc takes a non-const buffer; it does not write to it.
    ltc_decoder_write_float(d, const_cast<float*>(samples.data()), samples.size(), first);
    std::vector<ltc_frame> out;
    LTCFrameExt frame;
    while (ltc_decoder_read(d, &frame) != 0) {
        SMPTETimecode tc;
        ltc_frame_to_time(&tc, &frame.ltc, 0);
        out.push_back(
            {frame.off_start, timecode_seconds(tc.hours, tc.mins, tc.secs, tc.frame, m_rate), frame.reverse != 0});
    }
    return out;
}

} // namespace kr::formats
