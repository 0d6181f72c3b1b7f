// SMPTE LTC as a test plays it: libltc itself encodes 25 fps timecode from 01:00:00:00, its
// source `ppm` fast against the sample clock, with a jump of the timecode (a seek on the show
// controller) and a dropout (silence: the cable pulled). The truth is the encoder's own frame
// starts. Used by the host chase test (player.TimecodeChase) and by the ALSA loopback guest's
// ltc_chase_run.
#pragma once

#include <ltc.h>

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace kr::test {

struct ltc_signal_options {
    double sample_rate = 48000;
    double seconds = 10;   ///< the signal's length
    double ppm = 0;        ///< the source this fast: each frame spans fewer samples
    float amplitude = 1;   ///< peak, of full scale
    double jump_at_s = -1; ///< the timecode jumps here (no jump if negative) …
    int jump_by_s = 0;     ///< … by this many seconds
    double dropout_at_s = -1;
    double dropout_s = 0;
};

struct ltc_signal {
    double sample_rate = 48000;
    std::vector<float> samples;
    std::vector<std::pair<double, double>> frames; ///< (first sample, timecode seconds)

    /// The timecode (seconds) at sample s, from the frame starts; -1 outside them. Across the
    /// jump the frame before it runs on at one frame per frame.
    [[nodiscard]] double timecode_at(double s) const {
        const auto it =
            std::upper_bound(frames.begin(), frames.end(), s, [](double v, const auto& f) { return v < f.first; });
        if (it == frames.begin() || it == frames.end()) {
            return -1;
        }
        const auto& a = *(it - 1);
        const auto& b = *it;
        const double span = b.second - a.second > 0.5 ? 1.0 / 25 : b.second - a.second;
        return a.second + span * (s - a.first) / (b.first - a.first);
    }
};

[[nodiscard]] inline ltc_signal encode_ltc(const ltc_signal_options& o) {
    ltc_signal e;
    e.sample_rate = o.sample_rate;
    LTCEncoder* enc = ltc_encoder_create(o.sample_rate / (1 + o.ppm * 1e-6), 25, LTC_TV_625_50, LTC_BGF_DONT_TOUCH);
    SMPTETimecode tc{};
    tc.hours = 1;
    ltc_encoder_set_timecode(enc, &tc);
    double tc_s = 3600;
    bool jumped = o.jump_at_s < 0;
    while (static_cast<double>(e.samples.size()) < o.seconds * o.sample_rate) {
        if (!jumped && static_cast<double>(e.samples.size()) >= o.jump_at_s * o.sample_rate) {
            jumped = true;
            tc_s += o.jump_by_s;
            ltc_encoder_get_timecode(enc, &tc);
            int secs = tc.secs + o.jump_by_s;
            while (secs >= 60) {
                secs -= 60;
                ++tc.mins;
            }
            tc.secs = static_cast<unsigned char>(secs);
            ltc_encoder_set_timecode(enc, &tc);
        }
        e.frames.emplace_back(static_cast<double>(e.samples.size()), tc_s);
        ltc_encoder_encode_frame(enc);
        ltcsnd_sample_t* buf = nullptr;
        const int n = ltc_encoder_get_bufferptr(enc, &buf, 1);
        for (int i = 0; i < n; ++i) {
            e.samples.push_back(o.amplitude * (static_cast<float>(buf[i]) - 128.0f) / 127.0f);
        }
        ltc_encoder_inc_timecode(enc);
        tc_s += 1.0 / 25;
    }
    ltc_encoder_free(enc);
    if (o.dropout_at_s >= 0) {
        const auto d0 = std::min(e.samples.size(), static_cast<std::size_t>(o.dropout_at_s * o.sample_rate));
        const auto d1 =
            std::min(e.samples.size(), static_cast<std::size_t>((o.dropout_at_s + o.dropout_s) * o.sample_rate));
        std::fill(e.samples.begin() + static_cast<std::ptrdiff_t>(d0),
                  e.samples.begin() + static_cast<std::ptrdiff_t>(d1), 0.0f);
    }
    return e;
}

} // namespace kr::test
