// Inside the aloop guest (run.sh): keyrig's audio clock against a real ALSA card — the kernel's
// snd-aloop, whose "PCM Rate Shift" makes its clock run fast or slow. Plays SECONDS of a stream
// on hw:Loopback,0,0 through the ALSA backend, ticks at 100 Hz on CLOCK_MONOTONIC deadlines,
// and records at each tick the show time the player would use (audio_clock::elapsed, for the
// tick's deadline, as the tick loop asks it) and every
// position reading the card published. Afterwards each tick's error is its show time minus the
// card's position at that moment on the line through all of the run's readings (the card's
// steady clock, known only after the fact). Prints, exactly:
//   audio-lock: shift_ppm=+1000 p99_ms=P max_ms=M underruns=U
// and exits 1 if p99 ≥ 1 ms or max ≥ 2 ms (after the first lock; the worst is never hidden),
// or if the card's rate or the show clock's rate over the run is 100 ppm or more off.
//   audio_lock_run SHIFT_PPM SECONDS [dump]      (dump: every reading and tick, for a closer look)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <variant>
#include <vector>

#include "kr/firmware/player/audio_clock.hpp"
#include "kr/hal/alsa/alsa_output.hpp"
#include "kr/hal/posix/posix_clock.hpp"

namespace {

// A quiet tone: what is played does not matter to the clock, only that the card plays it.
class tone final : public kr::hal::audio_stream {
public:
    bool fill(std::int64_t first, float* out, std::uint32_t count) noexcept override {
        for (std::uint32_t i = 0; i < count; ++i) {
            out[i] = 0.1f * static_cast<float>(std::sin(static_cast<double>(first + i) * 2 * 3.14159265 * 440 / 48000));
        }
        return true;
    }
    std::uint32_t channels() const noexcept override { return 1; }
    std::uint32_t sample_rate() const noexcept override { return 48000; }
};

} // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: audio_lock_run SHIFT_PPM SECONDS\n");
        return 2;
    }
    const int shift = std::atoi(argv[1]);
    const double seconds = std::atof(argv[2]);
    tone stream;
    kr::hal::alsa::alsa_options ao;
    ao.device = "hw:Loopback,0,0";
    auto opened = kr::hal::alsa::alsa_output::open(ao, stream);
    if (auto* why = std::get_if<std::string>(&opened)) {
        std::fprintf(stderr, "audio_lock_run: %s\n", why->c_str());
        return 1;
    }
    auto& card = *std::get<std::unique_ptr<kr::hal::alsa::alsa_output>>(opened);
    std::fprintf(stderr, "audio_lock_run: %s\n", card.description().c_str());
    kr::hal::posix::posix_clock clock;
    kr::player::audio_clock_options co;
    co.tick_rate_hz = 100;
    kr::player::audio_clock show_clock(card, co);
    (void)card.start();
    show_clock.restart();

    struct tick_record {
        kr::core::micros at;
        double show_us;
        bool locked;
    };
    std::vector<tick_record> ticks;
    std::vector<kr::hal::audio_position> readings;
    const kr::core::micros start = clock.now() + 10'000;
    const auto count = static_cast<std::int64_t>(seconds * 100);
    for (std::int64_t j = 0; j < count; ++j) {
        // As the tick loop does: the tick's show time is for its deadline (a late wake-up is
        // counted as lateness by the loop, not taken out of the show's timing).
        const kr::core::micros now = start + j * 10'000;
        (void)clock.sleep_until(now);
        const kr::hal::audio_position p = card.position();
        if (p.sequence != 0 && (readings.empty() || readings.back().sequence != p.sequence)) {
            readings.push_back(p);
        }
        show_clock.on_tick(j, now);
        ticks.push_back({now, static_cast<double>(show_clock.elapsed(j)), show_clock.stats().locked});
    }
    // The last readings, for the interpolation of the last ticks.
    (void)clock.sleep_until(clock.now() + 50'000);
    if (const auto p = card.position(); p.sequence != readings.back().sequence) {
        readings.push_back(p);
    }
    card.stop();

    // The reference: the card's clock as the line through all its readings of the run (two
    // passes, the second without readings more than 1 ms off) — steady, as a card's crystal is,
    // and known only after the fact. The readings' own scatter about it is printed too.
    auto fit_all = [&](double limit_us, double& a, double& b) {
        double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
        const double x0 = static_cast<double>(readings.front().at), y0 = static_cast<double>(readings.front().frame);
        for (const auto& p : readings) {
            const double x = static_cast<double>(p.at) - x0, y = static_cast<double>(p.frame) - y0;
            if (limit_us > 0 && std::abs(y - (a + b * x)) > limit_us * b) {
                continue;
            }
            n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
        }
        b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        a = (sy - b * sx) / n;
        return [x0, y0, a, b](double t) { return y0 + a + b * (t - x0); };
    };
    double a = 0, b = 0;
    fit_all(0, a, b);
    const auto card_frame = fit_all(1000, a, b);
    if (argc > 3) {
        for (const auto& p : readings) {
            std::printf("R %lld %lld\n", static_cast<long long>(p.at), static_cast<long long>(p.frame));
        }
        for (const tick_record& t : ticks) {
            std::printf("T %lld %.1f\n", static_cast<long long>(t.at), t.show_us);
        }
    }
    std::vector<double> scatter;
    for (const auto& p : readings) {
        scatter.push_back(std::abs(static_cast<double>(p.frame) - card_frame(static_cast<double>(p.at))) / 48.0);
    }
    std::sort(scatter.begin(), scatter.end());
    std::vector<double> errors;
    for (const tick_record& t : ticks) {
        if (t.locked && t.at >= readings.front().at) {
            errors.push_back(std::abs(t.show_us - card_frame(static_cast<double>(t.at)) * 1e6 / 48000) / 1000);
        }
    }
    std::sort(errors.begin(), errors.end());
    const double p99 =
        errors.empty() ? 1e9 : errors[static_cast<std::size_t>(0.99 * static_cast<double>(errors.size() - 1))];
    const double max = errors.empty() ? 1e9 : errors.back();
    const auto& s = show_clock.stats();
    std::printf("audio-lock: shift_ppm=%+d p99_ms=%.3f max_ms=%.3f underruns=%llu\n", shift, p99, max,
                static_cast<unsigned long long>(card.counters().underruns));
    std::printf("audio-lock detail: ticks=%zu compared=%zu readings=%zu jumps=%u rejected=%llu "
                "reading_scatter_p99_ms=%.3f reading_scatter_max_ms=%.3f\n",
                ticks.size(), errors.size(), readings.size(), s.jumps, static_cast<unsigned long long>(s.rejected),
                scatter[static_cast<std::size_t>(0.99 * static_cast<double>(scatter.size() - 1))], scatter.back());
    std::fflush(stdout);
    // The card's clock did run at the shift asked (else the test proves nothing), and the show
    // clock ran at that rate: a tick-index clock would end tick_clock_end_ms off. The show
    // clock's rate is the slope of its show time over the locked ticks of the whole run — what
    // the show did. The reference line's own rate at the end (its last 4 s window) is printed
    // beside it but not judged: it only carries the show time across one card period (10 ms,
    // where 100 ppm is 1 µs), and on a busy machine a window of late readings tilts it by
    // ~100 ppm while the show time stays within the p99 above.
    double show_ppm = 0;
    {
        double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
        const double x0 = static_cast<double>(ticks.front().at);
        for (const tick_record& t : ticks) {
            if (t.locked && t.at >= readings.front().at) {
                const double x = static_cast<double>(t.at) - x0;
                n += 1, sx += x, sy += t.show_us, sxx += x * x, sxy += x * t.show_us;
            }
        }
        show_ppm = n > 2 ? ((n * sxy - sx * sy) / (n * sxx - sx * sx) - 1) * 1e6 : 1e9;
    }
    const double card_ppm = (b / 0.048 - 1) * 1e6;
    const double tick_clock_end_ms = std::abs(
        static_cast<double>(ticks.back().at - ticks.front().at) / 1000 -
        (card_frame(static_cast<double>(ticks.back().at)) - card_frame(static_cast<double>(ticks.front().at))) / 48.0);
    std::printf("audio-lock rates: card_ppm=%.1f show_clock_ppm=%.1f line_last_window_ppm=%.1f "
                "tick_clock_end_ms=%.1f\n",
                card_ppm, show_ppm, (s.rate_ratio - 1) * 1e6, tick_clock_end_ms);
    std::fflush(stdout);
    const bool rates_right = std::abs(card_ppm - shift) < 100 && std::abs(show_ppm - card_ppm) < 100;
    const bool good = p99 < 1.0 && max < 2.0 && errors.size() > ticks.size() * 9 / 10 && rates_right;
    return good ? 0 : 1;
}
