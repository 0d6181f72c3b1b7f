// Chasing SMPTE LTC (timecode_chase.hpp, formats/audio/ltc_reader.hpp) on timecode that libltc
// itself encodes: 25 fps from 01:00:00:00, the timecode source 0.1 % fast against the capture
// clock, a 1.5 s dropout (the cable pulled) and a jump of +10 s (a seek on the show controller).
// The capture is simulated (48 kHz exactly, read in 10 ms blocks, 10 ms late); the truth is the
// encoder's own frame starts. Error = the show time at each tick minus the timecode then.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "kr/firmware/player/outside_clock.hpp"
#include "kr/firmware/player/timecode_chase.hpp"
#include "kr/formats/audio/ltc_reader.hpp"
#include "player_fixture.hpp"
#include "support/ltc_signal.hpp"

namespace {

using kr::core::micros;
constexpr double capture_rate = 48000;

kr::test::ltc_signal encode(double seconds, double ppm, double jump_at_s, int jump_by_s, double dropout_at_s,
                            double dropout_s) {
    kr::test::ltc_signal_options o;
    o.sample_rate = capture_rate;
    o.seconds = seconds;
    o.ppm = ppm;
    o.jump_at_s = jump_at_s;
    o.jump_by_s = jump_by_s;
    o.dropout_at_s = dropout_at_s;
    o.dropout_s = dropout_s;
    return kr::test::encode_ltc(o);
}

TEST(TimecodeChase, FollowsLtcThroughADropoutAndAJump) {
    const double seconds = 30, jump_at = 20, dropout_at = 10, dropout = 1.5;
    const kr::test::ltc_signal e = encode(seconds, 1000, jump_at, 10, dropout_at, dropout);
    kr::formats::timecode_rate rate{25, false};
    kr::formats::ltc_reader reader(capture_rate, rate);
    kr::player::timecode_options o;
    o.tick_rate_hz = 100;
    o.frames_per_second = 25;
    o.tc_start_s = 3600; // show time 0 at 01:00:00:00
    o.freewheel_us = 2'000'000;
    kr::player::timecode_chase chase(o);
    std::vector<double> errors;
    std::size_t fed = 0;
    bool stopped = false;
    const auto ticks = static_cast<std::int64_t>((seconds - 0.1) * 100);
    for (std::int64_t j = 0; j < ticks; ++j) {
        const micros now = j * 10'000;
        // What the capture has delivered by now: 10 ms blocks, the newest 10 ms late.
        const auto available =
            static_cast<std::size_t>(std::max(0.0, (static_cast<double>(now) / 1e6 - 0.01) * capture_rate));
        while (fed + 480 <= std::min(available, e.samples.size())) {
            for (const auto& f : reader.read(std::span(e.samples).subspan(fed, 480), static_cast<std::int64_t>(fed))) {
                chase.add_frame(
                    static_cast<micros>(std::llround(static_cast<double>(f.first_sample) * 1e6 / capture_rate)),
                    f.seconds);
            }
            fed += 480;
        }
        chase.on_tick(j, now);
        stopped = stopped || chase.state() == kr::player::chase_state::stopped;
        const double t = static_cast<double>(now) / 1e6;
        const double truth = e.timecode_at(t * capture_rate);
        const bool settling = (t >= jump_at && t < jump_at + 0.5) || t < 1.0;
        if (truth > 0 && !settling && chase.state() != kr::player::chase_state::locking) {
            errors.push_back(std::abs(static_cast<double>(chase.elapsed(j)) / 1e6 - (truth - 3600)) * 1000);
        }
    }
    std::sort(errors.begin(), errors.end());
    const double p99 = errors[static_cast<std::size_t>(0.99 * static_cast<double>(errors.size() - 1))];
    const auto s = chase.stats();
    std::printf("ltc-chase (simulated capture): p99_ms=%.3f max_ms=%.3f dropouts=%u relocations=%u invalid=%llu "
                "rate_ppm=%.0f ticks=%zu\n",
                p99, errors.back(), s.dropouts, s.relocations, static_cast<unsigned long long>(s.invalid),
                (s.rate_ratio - 1) * 1e6, errors.size());
    EXPECT_LT(p99, 2.0);
    EXPECT_LT(errors.back(), 5.0);
    EXPECT_EQ(s.dropouts, 1u) << "the 1.5 s dropout, freewheeled";
    EXPECT_FALSE(stopped) << "freewheel (2 s) outlasts the dropout";
    EXPECT_EQ(s.relocations, 1u) << "the +10 s jump";
    EXPECT_NEAR(s.rate_ratio, 1.001, 100e-6);
    EXPECT_GT(errors.size(), 2500u);
}

TEST(TimecodeChase, StopsWhenTheTimecodeStopsBeyondTheFreewheel) {
    const kr::test::ltc_signal e = encode(6, 0, 100, 0, 3, 10); // timecode for 3 s, then silence
    kr::formats::ltc_reader reader(capture_rate, {25, false});
    kr::player::timecode_options o;
    o.tc_start_s = 3600;
    kr::player::timecode_chase chase(o);
    std::size_t fed = 0;
    kr::player::chase_state at_2s{}, at_3_5s{}, at_5s{};
    for (std::int64_t j = 0; j < 580; ++j) {
        const micros now = j * 10'000;
        const auto available =
            static_cast<std::size_t>(std::max(0.0, (static_cast<double>(now) / 1e6 - 0.01) * capture_rate));
        while (fed + 480 <= std::min(available, e.samples.size())) {
            for (const auto& f : reader.read(std::span(e.samples).subspan(fed, 480), static_cast<std::int64_t>(fed))) {
                chase.add_frame(static_cast<micros>(static_cast<double>(f.first_sample) * 1e6 / capture_rate),
                                f.seconds);
            }
            fed += 480;
        }
        chase.on_tick(j, now);
        at_2s = j == 200 ? chase.state() : at_2s;
        at_3_5s = j == 350 ? chase.state() : at_3_5s;
        at_5s = j == 500 ? chase.state() : at_5s;
    }
    EXPECT_EQ(at_2s, kr::player::chase_state::locked);
    EXPECT_EQ(at_3_5s, kr::player::chase_state::freewheel);
    EXPECT_EQ(at_5s, kr::player::chase_state::stopped);
    // Stopped, the show holds where the timecode left it (about 3 s in).
    EXPECT_NEAR(static_cast<double>(chase.elapsed(600)) / 1e6, 3.0 + 1.0, 0.1) << "freewheeled 1 s past the last frame";
}

// Timecode frames as a decoder hands them over: 25 fps from 0, each passed on once it has been
// received whole; `jump_at_s` into the play the timecode jumps by `jump_by_s` (a seek on the show
// controller); after `end_s` it stops.
class frames_clock final : public kr::player::outside_clock {
public:
    frames_clock(micros t0, double jump_at_s, double jump_by_s, double end_s)
        : m_t0(t0), m_jump_at_s(jump_at_s), m_jump_by_s(jump_by_s), m_end_s(end_s), m_chase(options()) {}
    void on_tick(std::int64_t j, micros now) noexcept override {
        while (true) {
            const micros start = m_t0 + m_next * 40'000;
            if (start + 40'000 > now || static_cast<double>(m_next) / 25 >= m_end_s) {
                break;
            }
            m_chase.add_frame(start, timecode_at(start));
            ++m_next;
        }
        m_chase.on_tick(j, now);
    }
    const kr::player::play_timebase& timebase() const noexcept override { return m_chase; }
    bool ended() const noexcept override { return m_chase.state() == kr::player::chase_state::stopped; }
    /// The timecode (s) playing at monotonic time t.
    double timecode_at(micros t) const {
        const double s = static_cast<double>(t - m_t0) / 1e6;
        return s + (s >= m_jump_at_s ? m_jump_by_s : 0);
    }
    const kr::player::timecode_chase& chase() const { return m_chase; }

private:
    static kr::player::timecode_options options() {
        kr::player::timecode_options o;
        o.tick_rate_hz = 100;
        return o;
    }
    micros m_t0;
    double m_jump_at_s, m_jump_by_s, m_end_s;
    std::int64_t m_next = 0;
    kr::player::timecode_chase m_chase;
};

// A relocation of the timecode is a jump of the show's targets, taken by the safety envelope as
// homing takes the first frame: at the rig's speed and acceleration, without overshoot; the
// motion then runs with the timecode again. A ramp 0 → 100 over 20 s (5 units/s), the axis
// limited to 50 units/s and 250 units/s²; 5 s in, the timecode jumps +10 s (the target from 25
// to 75).
TEST(PlayerTimecode, ARelocationMovesWithinTheEnvelopeAndRunsOnWithTheTimecode) {
    const std::string show = R"({"keyrig": 1, "channels": [{"name": "neck", "type": "scalar",
        "keys": [{"t": 0, "v": 0}, {"t": 20, "v": 100}]}]})";
    const std::string rig = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
        "outputs": [{"channel": "neck", "device": "bench", "register": 3, "map": {"in": [0, 100], "out": [0, 10000]},
                     "limits": {"min": 0, "max": 100}, "max_speed": 50, "max_acceleration": 250}]})";
    kr::test::sim_rig r(show, rig);
    frames_clock timecode(r.clock.now(), 5, 10, 12);
    r.the_player->follow_clock(timecode);
    r.run(20'000'000);
    EXPECT_TRUE(r.the_player->finished()) << "the timecode stopped at 12 s: so did the show";
    EXPECT_EQ(timecode.chase().stats().relocations, 1u);
    const auto writes = r.series(3);
    ASSERT_GT(writes.size(), 1000u);
    // Counts = 100 × units; the target at a write is the ramp at the timecode then.
    auto target = [&](micros at) { return 500.0 * std::clamp(timecode.timecode_at(at), 0.0, 20.0); };
    double worst_speed = 0, worst_acceleration = 0, worst_overshoot = 0, worst_after = 0;
    micros caught_up = 0;
    for (std::size_t i = 0; i < writes.size(); ++i) {
        const auto& w = writes[i];
        const double tc = timecode.timecode_at(w.at);
        if (i >= 1) {
            worst_speed = std::max(worst_speed, std::abs(static_cast<double>(w.value - writes[i - 1].value)));
        }
        if (i >= 2) {
            worst_acceleration =
                std::max(worst_acceleration,
                         std::abs(static_cast<double>(w.value - 2 * writes[i - 1].value + writes[i - 2].value)));
        }
        if (tc >= 15 && tc < 22) { // after the jump, while the timecode runs
            worst_overshoot = std::max(worst_overshoot, w.value - target(w.at));
            if (caught_up == 0 && std::abs(w.value - target(w.at)) <= 1) {
                caught_up = w.at;
            }
            if (caught_up != 0) {
                worst_after = std::max(worst_after, std::abs(w.value - target(w.at)));
            }
        }
    }
    const double catch_up_s = caught_up == 0 ? 1e9 : timecode.timecode_at(caught_up) - 15;
    std::printf("timecode relocation: worst step %.0f counts/tick (limit 50), worst change of step %.1f (limit 2.5), "
                "overshoot %.1f counts, caught up %.2f s after the jump, then within %.1f counts\n",
                worst_speed, worst_acceleration, worst_overshoot, catch_up_s, worst_after);
    EXPECT_LE(worst_speed, 50 + 1) << "50 units/s = 50 counts per 10 ms tick (+1: rounding)";
    EXPECT_LE(worst_acceleration, 2.5 + 2) << "250 units/s² = 2.5 counts per tick² (+2: rounding)";
    EXPECT_LE(worst_overshoot, 1) << "never past the moving target";
    // 50 units to close at 45 units/s, plus the acceleration ramps: about 1.3 s.
    EXPECT_LT(catch_up_s, 1.6);
    EXPECT_LE(worst_after, 2) << "then it runs with the timecode";
}

TEST(Timecode, DropFrameSecondsAreSmpteNumbering) {
    const kr::formats::timecode_rate df{30, true};
    // 00:01:00;02 is frame 1800 (frames ;00 and ;01 of minute 1 do not exist): 1800 × 1001/30000 s.
    EXPECT_NEAR(kr::formats::timecode_seconds(0, 1, 0, 2, df), 1800 * 1001.0 / 30000, 1e-12);
    // 00:10:00;00 is frame 17982 (every tenth minute keeps its frames).
    EXPECT_NEAR(kr::formats::timecode_seconds(0, 10, 0, 0, df), 17982 * 1001.0 / 30000, 1e-12);
    EXPECT_NEAR(*kr::formats::parse_timecode("01:00:00:00", {25, false}), 3600, 1e-12);
    EXPECT_FALSE(kr::formats::parse_timecode("01:00:00:25", {25, false}).has_value());
    EXPECT_FALSE(kr::formats::parse_timecode_rate("23.976").has_value());
}

} // namespace
