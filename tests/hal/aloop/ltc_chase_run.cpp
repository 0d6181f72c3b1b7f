// Inside the aloop guest (run.sh ltc): SMPTE LTC chased on a real ALSA card. libltc encodes 25 fps
// timecode from 01:00:00:00 whose source runs 0.1 % fast, with a 1.5 s dropout (silence) at 10 s
// and a +10 s jump at 25 s; our ALSA backend plays it into hw:Loopback,0,0, and keyrig's timecode
// input (ALSA capture, libltc, timecode_chase) chases it from hw:Loopback,1,0 at 100 Hz ticks.
// The truth: the playback card's own position readings (which sample is being played at the
// tick's deadline, on the line through all of the run's readings) and the encoder's frame starts.
// Prints, exactly:   ltc-chase: p99_ms=P max_ms=M dropouts=D relocations=R
// and exits 1 unless p99 < 2 ms, the dropout was freewheeled (no stop) and the jump relocated.
//   ltc_chase_run SECONDS
//   ltc_chase_run generate SECONDS    only plays that timecode (then stops): for keyrig play
//                                     --clock ltc on the capture side (run.sh ltc-play)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "kr/firmware/boards/linux/ltc_input.hpp"
#include "kr/hal/alsa/alsa_output.hpp"
#include "kr/hal/posix/posix_clock.hpp"
#include "support/ltc_signal.hpp"

namespace {

constexpr double rate = 48000;

// The timecode, played: the encoded signal as the loopback's playback stream.
struct timecode_audio final : kr::hal::audio_stream {
    kr::test::ltc_signal signal;
    bool fill(std::int64_t first, float* out, std::uint32_t count) noexcept override {
        for (std::uint32_t i = 0; i < count; ++i) {
            const auto n = static_cast<std::size_t>(first + i);
            out[i] = n < signal.samples.size() ? signal.samples[n] : 0.0f;
        }
        return true;
    }
    std::uint32_t channels() const noexcept override { return 1; }
    std::uint32_t sample_rate() const noexcept override { return 48000; }
    double timecode_at(double s) const { return signal.timecode_at(s); }
};

// 25 fps LTC from 01:00:00:00 at half scale, its source 0.1 % fast, silent for `dropout` s at
// `dropout_at` and jumping +10 s at `jump_at`, for `seconds` + 2 s.
timecode_audio make_timecode(double seconds, double dropout_at, double dropout, double jump_at) {
    kr::test::ltc_signal_options o;
    o.sample_rate = rate;
    o.seconds = seconds + 2;
    o.ppm = 1000;
    o.amplitude = 0.5f;
    o.jump_at_s = jump_at;
    o.jump_by_s = 10;
    o.dropout_at_s = dropout_at;
    o.dropout_s = dropout;
    timecode_audio tc;
    tc.signal = kr::test::encode_ltc(o);
    return tc;
}

// The loopback's playback side, playing `tc` once started (null, and why on stderr, if not).
std::unique_ptr<kr::hal::alsa::alsa_output> open_playback(timecode_audio& tc) {
    kr::hal::alsa::alsa_options po;
    po.device = "hw:Loopback,0,0";
    auto played = kr::hal::alsa::alsa_output::open(po, tc);
    if (auto* why = std::get_if<std::string>(&played)) {
        std::fprintf(stderr, "ltc_chase_run: %s\n", why->c_str());
        return nullptr;
    }
    return std::move(std::get<std::unique_ptr<kr::hal::alsa::alsa_output>>(played));
}

// Plays the timecode on hw:Loopback,0,0 to its end, then stops.
int generate(double seconds) {
    timecode_audio tc = make_timecode(seconds, 10, 1.5, seconds - 10);
    const auto played = open_playback(tc);
    if (!played) {
        return 1;
    }
    auto& card = *played;
    (void)card.start();
    kr::hal::posix::posix_clock clock;
    (void)clock.sleep_until(clock.now() + static_cast<kr::core::micros>((seconds + 2) * 1e6));
    card.stop();
    std::printf("ltc-generate: %.0f s of timecode played, underruns=%llu\n", seconds + 2,
                static_cast<unsigned long long>(card.counters().underruns));
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    if (argc > 2 && std::string(argv[1]) == "generate") {
        return generate(std::atof(argv[2]));
    }
    const double seconds = argc > 1 ? std::atof(argv[1]) : 40;
    const double jump_at = seconds - 10, dropout_at = 10, dropout = 1.5;
    timecode_audio tc = make_timecode(seconds, dropout_at, dropout, jump_at);
    const auto played = open_playback(tc);
    if (!played) {
        return 1;
    }
    auto& card = *played;
    kr::player::ltc_input_options lo;
    lo.device = "hw:Loopback,1,0";
    lo.tc_start_s = 3600;
    lo.freewheel_us = 2'000'000;
    auto opened = kr::player::ltc_input::open(lo);
    if (auto* why = std::get_if<std::string>(&opened)) {
        std::fprintf(stderr, "ltc_chase_run: %s\n", why->c_str());
        return 1;
    }
    auto& input = *std::get<std::unique_ptr<kr::player::ltc_input>>(opened);
    kr::hal::posix::posix_clock clock;
    (void)card.start();
    struct tick {
        kr::core::micros at;
        double show_s;
        kr::player::chase_state state;
    };
    std::vector<tick> ticks;
    std::vector<kr::hal::audio_position> readings;
    bool stopped = false;
    const kr::core::micros start = clock.now() + 10'000;
    for (std::int64_t j = 0; j < static_cast<std::int64_t>(seconds * 100); ++j) {
        const kr::core::micros now = start + j * 10'000;
        (void)clock.sleep_until(now);
        const auto p = card.position();
        if (p.sequence != 0 && (readings.empty() || readings.back().sequence != p.sequence)) {
            readings.push_back(p);
        }
        input.on_tick(j, now);
        stopped = stopped || input.chase().state() == kr::player::chase_state::stopped;
        ticks.push_back({now, static_cast<double>(input.chase().elapsed(j)) / 1e6, input.chase().state()});
    }
    card.stop();
    // The card's clock: the line through all its readings (sample played at monotonic time).
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double x0 = static_cast<double>(readings.front().at);
    for (const auto& r : readings) {
        const double x = static_cast<double>(r.at) - x0, y = static_cast<double>(r.frame);
        n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx), a = (sy - b * sx) / n;
    std::vector<double> errors;
    for (const tick& k : ticks) {
        const double played_sample = a + b * (static_cast<double>(k.at) - x0);
        const double truth = tc.timecode_at(played_sample);
        const double s = played_sample / rate;
        const bool settling = (s >= jump_at - 0.05 && s < jump_at + 0.5) || s < 1.0;
        if (truth > 0 && !settling &&
            (k.state == kr::player::chase_state::locked || k.state == kr::player::chase_state::freewheel)) {
            errors.push_back(std::abs(k.show_s - (truth - 3600)) * 1000);
        }
    }
    std::sort(errors.begin(), errors.end());
    const double p99 =
        errors.empty() ? 1e9 : errors[static_cast<std::size_t>(0.99 * static_cast<double>(errors.size() - 1))];
    const double max = errors.empty() ? 1e9 : errors.back();
    const auto st = input.chase().stats();
    std::printf("ltc-chase: p99_ms=%.3f max_ms=%.3f dropouts=%u relocations=%u\n", p99, max, st.dropouts,
                st.relocations);
    std::printf("ltc-chase detail: ticks=%zu compared=%zu frames=%llu invalid=%llu rate_ppm=%.1f overruns=%llu "
                "underruns=%llu stopped=%d\n",
                ticks.size(), errors.size(), static_cast<unsigned long long>(st.frames),
                static_cast<unsigned long long>(st.invalid), (st.rate_ratio - 1) * 1e6,
                static_cast<unsigned long long>(input.overruns()),
                static_cast<unsigned long long>(card.counters().underruns), stopped ? 1 : 0);
    std::fflush(stdout);
    const bool good =
        p99 < 2.0 && st.dropouts >= 1 && !stopped && st.relocations == 1 && errors.size() > ticks.size() * 8 / 10;
    return good ? 0 : 1;
}
