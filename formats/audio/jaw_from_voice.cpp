#include "kr/formats/audio/jaw_from_voice.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kr::formats {
namespace {

// A second-order section (the RBJ audio-EQ cookbook's low- and high-pass, Q = 1/√2).
struct biquad {
    double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;

    static biquad make(bool high, double f, double fs) {
        const double w = 2 * std::numbers::pi * f / fs, c = std::cos(w), alpha = std::sin(w) / (2 * std::sqrt(0.5));
        const double a0 = 1 + alpha;
        biquad q;
        q.b0 = (high ? (1 + c) / 2 : (1 - c) / 2) / a0;
        q.b1 = (high ? -(1 + c) : 1 - c) / a0;
        q.b2 = q.b0;
        q.a1 = -2 * c / a0;
        q.a2 = (1 - alpha) / a0;
        return q;
    }
    double step(double x) {
        const double y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
        x2 = x1, x1 = x, y2 = y1, y1 = y;
        return y;
    }
};

} // namespace

std::vector<double> voice_envelope(std::span<const float> mono, double sample_rate, const jaw_options& o) {
    std::vector<double> frames;
    if (mono.empty() || !(sample_rate > 0)) {
        return frames;
    }
    const double high = std::min(o.high_hz, 0.45 * sample_rate);
    // Two sections each side: 24 dB per octave outside the voice band.
    biquad hp1 = biquad::make(true, o.low_hz, sample_rate), hp2 = hp1;
    biquad lp1 = biquad::make(false, high, sample_rate), lp2 = lp1;
    // The envelope: each frame's peak of the voice band, followed with separate attack and
    // release (per frame: a voice's waveform peaks once a cycle, so a follower per sample would
    // climb only at the crests and open late).
    const double frame_s = o.frame_ms * 1e-3;
    const double attack = 1 - std::exp(-frame_s / (o.attack_ms * 1e-3));
    const double release = 1 - std::exp(-frame_s / (o.release_ms * 1e-3));
    const auto per_frame = std::max<std::size_t>(1, static_cast<std::size_t>(frame_s * sample_rate));
    double env = 0, frame_peak = 0;
    for (std::size_t i = 0; i < mono.size(); ++i) {
        frame_peak = std::max(frame_peak, std::abs(lp2.step(lp1.step(hp2.step(hp1.step(mono[i]))))));
        if ((i + 1) % per_frame == 0) {
            env += (frame_peak - env) * (frame_peak > env ? attack : release);
            frames.push_back(env);
            frame_peak = 0;
        }
    }
    // The loud level: the 98th percentile of the frames (robust to a click). The opening is the
    // level in decibels below it over `range_db`: loudness as it is heard, so a soft syllable
    // still opens the jaw and the noise floor (range_db under the loud level) keeps it closed.
    std::vector<double> sorted(frames);
    std::sort(sorted.begin(), sorted.end());
    const double loud =
        sorted.empty() ? 0 : sorted[static_cast<std::size_t>(0.98 * static_cast<double>(sorted.size() - 1))];
    for (double& f : frames) {
        const double db = loud > 0 && f > 0 ? 20 * std::log10(f / loud) : -1e9;
        f = std::clamp(1 + db / o.range_db, 0.0, 1.0);
    }
    return frames;
}

std::vector<jaw_key> jaw_from_voice(std::span<const float> mono, double sample_rate, const jaw_options& o) {
    const std::vector<double> s = voice_envelope(mono, sample_rate, o);
    std::vector<jaw_key> keys;
    if (s.empty()) {
        return keys;
    }
    const double dt = o.frame_ms * 1e-3;
    // A frame's time is its end (the envelope there has seen the whole frame).
    auto key_at = [&](std::size_t i) {
        const double t = static_cast<double>(i + 1) * dt;
        if (!keys.empty() && t <= keys.back().t + 1e-9) {
            return;
        }
        keys.push_back({t, s[i]});
    };
    const auto hold_open = static_cast<std::size_t>(std::max(1.0, o.hold_open_ms / o.frame_ms));
    const auto hold_closed = static_cast<std::size_t>(std::max(1.0, o.hold_closed_ms / o.frame_ms));
    // Each extreme (a local max or min that turns by at least `turn`) is keyed where the
    // envelope first gets near it — so an opening is keyed where it is reached, not
    // where a ripple on top peaks — and, when it holds (a long vowel, a pause), also where it
    // leaves: the jaw then stays open, or closed, in between.
    auto extreme_keys = [&](std::size_t from, std::size_t to, bool top) {
        double extreme = s[from];
        for (std::size_t i = from; i <= to; ++i) {
            extreme = top ? std::max(extreme, s[i]) : std::min(extreme, s[i]);
        }
        // An opening is keyed once it is within 0.1 of its top (a vowel that swells slowly
        // opens the jaw as it starts), a closing within 0.05 of its bottom.
        const double near = top ? 0.1 : 0.05;
        std::size_t first = to, last = from;
        for (std::size_t i = from; i <= to; ++i) {
            if (std::abs(s[i] - extreme) <= near) {
                first = std::min(first, i);
                last = std::max(last, i);
            }
        }
        key_at(first);
        if (last >= first + (top ? hold_open : hold_closed)) {
            key_at(last);
        }
    };
    key_at(0);
    std::size_t run_start = 0; // where the current rise or fall began (the previous extreme)
    std::size_t extreme_i = 0;
    bool rising = s.size() > 1 && s[1] >= s[0];
    for (std::size_t i = 1; i < s.size(); ++i) {
        if (rising ? s[i] >= s[extreme_i] : s[i] <= s[extreme_i]) {
            extreme_i = i;
        } else if (std::abs(s[i] - s[extreme_i]) >= o.turn) {
            // It turned: the extreme of the run that just ended becomes keys.
            extreme_keys(run_start, i, rising);
            run_start = extreme_i;
            extreme_i = i;
            rising = !rising;
        }
    }
    extreme_keys(run_start, s.size() - 1, rising);
    key_at(s.size() - 1);
    return keys;
}

} // namespace kr::formats
