// The show clock locked to a sound card (audio_clock.hpp), on the simulated card: a clock that
// runs 0.1 % fast or slow against the monotonic clock, reports once per period with jittery
// timestamps and now and then a wild one. The error at each tick is the show time the player
// uses minus the show time of the sound heard at that moment — what the card truly plays, known
// exactly here — over every tick from the first lock on (the worst included).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "kr/firmware/player/audio_clock.hpp"
#include "kr/hal/sim/sim_audio_output.hpp"
#include "kr/hal/sim/sim_clock.hpp"
#include "player_fixture.hpp"

namespace {

using kr::core::micros;
using kr::hal::sim::sim_audio_options;
using kr::hal::sim::sim_audio_output;
using kr::hal::sim::sim_clock;
using kr::player::audio_clock;
using kr::player::audio_clock_options;

struct lock_figures {
    double p99_ms = 0, max_ms = 0;
    double tick_clock_end_ms = 0; ///< what a tick-index clock is off by at the end
    std::uint32_t jumps = 0;
    std::uint64_t rejected = 0;
    std::size_t ticks = 0;
};

double percentile(std::vector<double> v, double p) {
    if (v.empty()) {
        return 0;
    }
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// `seconds` of 100 Hz ticks with the card at `ppm`; `jump_at` (s, 0: none) seeks the card by
// `jump_frames`; errors are measured from the first lock on, except the half second after a seek.
lock_figures run_locked(double ppm, double seconds, sim_audio_options card_options = {}, micros latency = 0,
                        double jump_at = 0, std::int64_t jump_frames = 0) {
    sim_clock clock(1'000'000);
    card_options.rate_error_ppm = ppm;
    sim_audio_output card(clock, card_options);
    audio_clock_options o;
    o.tick_rate_hz = 100;
    o.latency_us = latency;
    audio_clock show_clock(card, o);
    (void)card.start();
    show_clock.restart();
    const micros start = clock.now();
    std::vector<double> errors;
    lock_figures f;
    const auto ticks = static_cast<std::int64_t>(seconds * 100);
    micros skip_until = 0;
    for (std::int64_t j = 0; j < ticks; ++j) {
        const micros now = start + j * 10'000;
        clock.advance_to(now);
        if (jump_at > 0 && j == static_cast<std::int64_t>(jump_at * 100)) {
            card.jump(jump_frames);
            skip_until = now + 500'000;
        }
        show_clock.on_tick(j, now);
        const double heard_us = card.true_frame_at(now - latency) * 1e6 / card_options.sample_rate;
        const double error_us = static_cast<double>(show_clock.elapsed(j)) - heard_us;
        if (show_clock.stats().locked && now >= skip_until && heard_us > 0) {
            errors.push_back(std::abs(error_us) / 1000.0);
        }
        if (j == ticks - 1) {
            f.tick_clock_end_ms = std::abs(static_cast<double>(j) * 10'000 - heard_us) / 1000.0;
        }
    }
    f.p99_ms = percentile(errors, 0.99);
    f.max_ms = errors.empty() ? 0 : *std::max_element(errors.begin(), errors.end());
    f.jumps = show_clock.stats().jumps;
    f.rejected = show_clock.stats().rejected;
    f.ticks = errors.size();
    return f;
}

class AudioLock : public testing::TestWithParam<int> {};

TEST_P(AudioLock, FollowsACardThatRunsFastOrSlowWithinAMillisecond) {
    const int ppm = GetParam();
    const lock_figures f = run_locked(ppm, 120);
    // The suite's log keeps this line (the real card under qemu prints the same, unsimulated).
    std::printf("audio-lock (simulated card): shift_ppm=%+d p99_ms=%.3f max_ms=%.3f ticks=%zu jumps=%u "
                "tick_clock_end_ms=%.1f\n",
                ppm, f.p99_ms, f.max_ms, f.ticks, f.jumps, f.tick_clock_end_ms);
    EXPECT_LT(f.p99_ms, 1.0);
    EXPECT_LT(f.max_ms, 2.0);
    EXPECT_EQ(f.jumps, 1u) << "one lock, no jump after it";
    EXPECT_GT(f.ticks, 11900u); // locked within the first second of 120
    if (ppm != 0) {
        // What the lock is for: a clock that counts ticks is 120 ms off after two minutes.
        EXPECT_GT(f.tick_clock_end_ms, 100.0);
    }
}

INSTANTIATE_TEST_SUITE_P(Rates, AudioLock, testing::Values(1000, 0, -1000), [](const auto& p) {
    return p.param > 0 ? "plus" + std::to_string(p.param) + "ppm"
                       : (p.param < 0 ? "minus" + std::to_string(-p.param) + "ppm" : std::string("nominal"));
});

TEST(AudioClock, LeavesWildReadingsOutOfTheFit) {
    sim_audio_options card;
    card.outlier_every = 7; // one reading in seven 4 ms late
    const lock_figures f = run_locked(1000, 30, card);
    EXPECT_LT(f.p99_ms, 1.0);
    EXPECT_LT(f.max_ms, 2.0);
    EXPECT_GT(f.rejected, 0u);
}

TEST(AudioClock, StaysOnTheCardWhenFortyPercentOfTheReadingsAreLate) {
    // A very busy machine: 40 % of the readings 0–8 ms late, all on the same side (the loopback
    // card under qemu had 5 % 1–4 ms late). A least-squares line, even with the readings more
    // than 1 ms off it left out, is pulled ~2.7 ms toward them; the line through the readings'
    // core is not, and the lock waits for 16 readings rather than trust the first few.
    sim_audio_options card;
    card.late_fraction = 0.4;
    card.late_max_us = 8000;
    for (const int ppm : {1000, -1000}) {
        const lock_figures f = run_locked(ppm, 60, card);
        std::printf("audio-lock (simulated card, 40%% of readings late): shift_ppm=%+d p99_ms=%.3f max_ms=%.3f\n", ppm,
                    f.p99_ms, f.max_ms);
        EXPECT_LT(f.p99_ms, 0.5);
        EXPECT_LT(f.max_ms, 1.0);
        EXPECT_EQ(f.jumps, 1u);
        EXPECT_GT(f.rejected, 0u);
    }
}

TEST(AudioClock, SubtractsTheOutputLatency) {
    // The sound is heard 120 ms after the card plays it: the show follows what is heard.
    const lock_figures f = run_locked(-1000, 30, {}, 120'000);
    EXPECT_LT(f.p99_ms, 1.0);
    EXPECT_LT(f.max_ms, 2.0);
}

TEST(AudioClock, JumpsWithTheCardOnASeekAndLocksAgain) {
    // 2 s into the stream the card jumps 3 s ahead: the show time jumps with it (a new
    // generation: the player re-samples its look-ahead), then stays within the bounds.
    const lock_figures f = run_locked(1000, 20, {}, 0, 5.0, 3 * 48000);
    EXPECT_EQ(f.jumps, 2u);
    EXPECT_LT(f.p99_ms, 1.0);
    EXPECT_LT(f.max_ms, 2.0);
}

// The player locked to the card: a 10 s ramp 0 → 100 on a register, the card 0.1 % fast. What
// the device receives at each tick is the show at the sound heard then; the play ends when the
// sound reaches the show's end, 10 ms per 10 s earlier than the tick index would.
TEST(PlayerAudio, TheMotionFollowsTheSoundAndEndsWithIt) {
    const std::string show = R"({"keyrig": 1, "channels": [{"name": "jaw", "type": "scalar",
        "keys": [{"t": 0, "v": 0}, {"t": 10, "v": 100}]}]})";
    const std::string rig = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
        "outputs": [{"channel": "jaw", "device": "bench", "register": 10, "map": {"in": [0, 100], "out": [0, 10000]},
                     "limits": {"min": 0, "max": 100}}]})";
    kr::test::sim_rig r(show, rig);
    sim_audio_options card_options;
    card_options.rate_error_ppm = 1000;
    sim_audio_output card(r.clock, card_options);
    r.the_player->follow_audio(card, {});
    r.run();
    const auto writes = r.series(10);
    ASSERT_GT(writes.size(), 900u);
    // Register value = show value × 100 = 10 × show seconds × 100 → show ms = value.
    double worst_ms = 0;
    std::size_t compared = 0;
    for (const auto& w : writes) {
        const double heard_ms = card.true_frame_at(w.at) * 1e3 / card_options.sample_rate;
        if (heard_ms < 500 || heard_ms > 9500) {
            continue; // the lock's first half second, and the hold at the end
        }
        worst_ms = std::max(worst_ms, std::abs(w.value - heard_ms));
        ++compared;
    }
    EXPECT_GT(compared, 850u);
    EXPECT_LT(worst_ms, 2.0 + 1.0) << "show time within 2 ms of the sound (+1 ms: the register's resolution)";
    // The end: the first frame of 100 (register 10000) is sent when the sound reaches 10 s.
    const auto end = std::find_if(writes.begin(), writes.end(), [](const auto& w) { return w.value == 10000; });
    ASSERT_NE(end, writes.end());
    EXPECT_NEAR(card.true_frame_at(end->at) * 1e3 / card_options.sample_rate, 10000, 10.0 + 1.0)
        << "within a tick (and the register's resolution) of the sound's 10 s";
    EXPECT_TRUE(r.the_player->finished());
    EXPECT_EQ(r.the_player->audio()->stats().jumps, 1u);
    EXPECT_NEAR(r.the_player->audio()->stats().rate_ratio, 1.001, 50e-6);
}

} // namespace
