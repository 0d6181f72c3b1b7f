// The player on the simulated HAL, in virtual time: homing, the safety envelope, loops, speed
// and start offset, start/stop triggers with debounce, stop ramps, e-stop latency and latching,
// the fault policies, and missed ticks. Expected values come from the show's own definition
// (the linear curve by hand, the limits as numbers), never from the player's output.
#include <cmath>

#include "player_fixture.hpp"

namespace {
using kr::core::micros;
using kr::player::player_state;
using kr::player::stop_reason;
using kr::test::sample_point;
using kr::test::sim_rig;

// jaw: 50 → 80 over 1 s, → 20 at 2 s. Register 10 holds value × 100 (0.01 resolution).
const std::string show_text = R"({"keyrig": 1, "name": "t", "channels": [
  {"name": "jaw", "type": "scalar", "interp": "linear",
   "keys": [{"t": 0, "v": 50}, {"t": 1, "v": 80}, {"t": 2, "v": 20}]}]})";

std::string rig_text(const std::string& output_extra = R"("safe": 0,)", const std::string& top_extra = "",
                     const std::string& device_extra = "") {
    return R"({"keyrig_rig": 1, "rate_hz": 100,
      "devices": [{"name": "bench", "type": "sim")" +
           device_extra + R"(}],
      "outputs": [{"channel": "jaw", "device": "bench", "register": 10,
                   "map": {"in": [0, 100], "out": [0, 10000]}, "limits": {"min": 0, "max": 90},)" +
           output_extra + R"( "max_speed": 100, "max_acceleration": 1000}])" + top_extra + "}";
}

double show_value(double t) { // the show's curve, by hand
    if (t <= 0)
        return 50;
    if (t <= 1)
        return 50 + 30 * t;
    if (t <= 2)
        return 80 - 60 * (t - 1);
    return 20;
}

TEST(Player, HomesFromTheSafePoseWithinTheLimitsThenPlaysTheShowExactly) {
    sim_rig r(show_text, rig_text());
    r.run();
    EXPECT_EQ(r.the_player->state(), player_state::done);
    EXPECT_EQ(r.the_player->reason(), stop_reason::show_end);
    const auto s = r.series(10);
    ASSERT_GT(s.size(), 250u);
    // Homing: from 0 up to 50, never faster than 100/s (1.00 per 10 ms tick = 100 words), the
    // speed changing by at most 1000/s² (10 words per tick per tick), never past 50.
    int previous = 0, previous_step = 0;
    std::size_t i = 0;
    for (; i < s.size() && s[i].value < 5000; ++i) {
        const int step = s[i].value - previous;
        EXPECT_LE(step, 100 + 1) << "tick " << i;
        EXPECT_LE(std::abs(step - previous_step), 10 + 1) << "tick " << i;
        EXPECT_GE(step, 0);
        previous = s[i].value;
        previous_step = step;
    }
    EXPECT_GT(i, 50u) << "a real ramp, not a slam: 50 units at ≤ 100/s take ≥ 0.5 s";
    EXPECT_EQ(s[0].value, 10) << "the first step from rest: a·dt² = 1000 × 0.01² = 0.1 → 10 words";
    // Playing: once at 50, each later tick shows the show's value at show time (k − k0)/rate.
    std::size_t first_play = i;
    while (first_play + 1 < s.size() && s[first_play + 1].value == 5000) {
        ++first_play; // the last homing tick lands on 50; the first play tick shows 50 again
    }
    const micros t0 = s[first_play].at;
    for (std::size_t j = first_play; j < s.size() && s[j].at - t0 <= 2'000'000; ++j) {
        const double t = static_cast<double>(s[j].at - t0) * 1e-6;
        // Following exactly needs 3000/s² when the show starts moving from rest and 9000/s² at the
        // corner at 1 s: there the 1000/s² envelope lags (and catches up within ~0.35 s).
        if (t < 0.2 || (t > 0.95 && t < 1.45)) {
            continue;
        }
        EXPECT_NEAR(s[j].value, std::round(show_value(t) * 100), 1) << "t = " << t;
    }
    // Stopping: from 20 back to the safe pose 0, within the same limits, ending exactly there.
    EXPECT_EQ(s.back().value, 0);
    for (std::size_t j = 1; j < s.size(); ++j) {
        EXPECT_LE(std::abs(s[j].value - s[j - 1].value), 101) << "speed limit at write " << j;
    }
}

TEST(Player, WithoutASafePoseStartsAtTheFirstFrameAndStopsWhereItIs) {
    sim_rig r(show_text, rig_text(""));
    r.run();
    const auto s = r.series(10);
    ASSERT_FALSE(s.empty());
    EXPECT_EQ(s.front().value, 5000) << "no safe pose: nothing to home from";
    EXPECT_EQ(s.back().value, 2000) << "the show's last value, held";
}

TEST(Player, ClampsToTheLimitsAndCountsEveryHit) {
    const std::string wild = R"({"keyrig": 1, "name": "t", "channels": [
      {"name": "jaw", "type": "scalar", "interp": "step",
       "keys": [{"t": 0, "v": 10}, {"t": 0.5, "v": 150}, {"t": 1.5, "v": 10}]}]})";
    sim_rig r(wild, rig_text(""));
    r.run();
    const auto s = r.series(10);
    int highest = 0;
    for (std::size_t j = 1; j < s.size(); ++j) {
        highest = std::max(highest, s[j].value);
        EXPECT_LE(std::abs(s[j].value - s[j - 1].value), 101) << "the jump to 150 is a ramp";
    }
    EXPECT_EQ(highest, 9000) << "150 asked, 90 is the limit";
    const auto a = r.the_player->axis(0);
    EXPECT_GT(a.limits.clamped, 90u); // ~1 s above the limit
    EXPECT_GT(a.limits.speed, 0u);
    EXPECT_GT(a.limits.acceleration, 0u);
}

TEST(Player, LoopsNTimesWithShowTimeFromTheTickIndex) {
    kr::player::player_options o;
    o.loops = 3;
    sim_rig r(show_text, rig_text(""), o);
    r.run();
    EXPECT_EQ(r.the_player->plays_completed(), 3u);
    const auto s = r.series(10);
    // Three plays of 2 s at 100 Hz: ~600 frames (+ the stop), and the value at the start of each
    // play is the show's first key again (the envelope ramps the 20 → 50 jump).
    EXPECT_GE(s.size(), 600u);
    EXPECT_LE(s.size(), 640u);
    int returns_to_first = 0;
    for (std::size_t j = 1; j < s.size(); ++j) {
        returns_to_first += s[j - 1].value < 2100 && s[j].value > s[j - 1].value && s[j].value < 2200;
    }
    EXPECT_GE(returns_to_first, 2);
    EXPECT_EQ(s.back().value, 2000);
}

TEST(Player, StartOffsetAndSpeedScale) {
    kr::player::player_options o;
    o.from_s = 1.0;
    o.speed = 1.2; // 72 units/s, within the 100/s limit
    sim_rig r(show_text, rig_text(""), o);
    r.run();
    const auto s = r.series(10);
    ASSERT_GE(s.size(), 50u);
    EXPECT_EQ(s.front().value, 8000) << "the show at 1 s";
    // 1 s of show at 1.2× speed: 0.833 s of ticks (after the envelope's start-up lag), counted
    // from the first play tick: the last of the leading frames at the show's 1 s (the homing
    // ticks before it, which also sample the play's first look-ahead, show the first frame too).
    ASSERT_EQ(s[1].value, 8000);
    std::size_t first_play = 1;
    while (first_play + 1 < s.size() && s[first_play + 1].value == 8000) {
        ++first_play;
    }
    ASSERT_LE(first_play, 10u) << "homing holds the first frame for at most horizon / 4 ticks";
    const micros t0 = s[first_play].at;
    for (const sample_point& p : s) {
        const double show_t = 1.0 + 1.2 * static_cast<double>(p.at - t0) * 1e-6;
        // Up to the corner at 2 s, where the look-ahead brakes in time: 72/s stops within
        // 72²/(2·1000) = 2.6 units, 36 ms of ticks — the show's abrupt stop needs more than the limit.
        if (show_t <= 1.9 && show_t > 1.4) {
            EXPECT_NEAR(p.value, std::round(show_value(show_t) * 100), 1) << "show t = " << show_t;
        }
    }
    // 1/1.2 s of play, then settling on the last frame within the acceleration limit (~50 ms):
    // nowhere near the 1 s an unscaled show would take.
    EXPECT_NEAR(static_cast<double>(s.back().at - t0) * 1e-6, 1.0 / 1.2 + 0.03, 0.04);
}

TEST(Player, WaitsForTheStartInputDebouncedAndStopsOnTheStopInput) {
    const std::string inputs = R"(, "inputs": {"start": {"device": "bench", "line": 0, "debounce_ms": 20},
                                               "stop": {"device": "bench", "line": 1}})";
    sim_rig r(show_text, rig_text(R"("safe": 0,)", inputs));
    // A bouncing press at 1.5 s (three contacts within 6 ms), a stop press at 2.5 s.
    r.inputs.script(1'500'000, 0, true);
    r.inputs.script(1'502'000, 0, false);
    r.inputs.script(1'504'000, 0, true);
    r.inputs.script(1'506'000, 0, false);
    r.inputs.script(1'508'000, 0, true);
    r.inputs.press(2'500'000, 1, 50'000);
    r.run(6'000'000);
    const auto s = r.series(10);
    ASSERT_FALSE(s.empty());
    EXPECT_GE(s.front().at, 1'500'000) << "nothing is driven before the start";
    EXPECT_LE(s.front().at, 1'510'000) << "homing starts on the tick after the press";
    // Stop at 2.5 s: ramp back to 0 at the limits, then idle (a start input exists: wait for it).
    micros stop_ramp_start = 0;
    for (const sample_point& p : s) {
        if (p.at >= 2'500'000 && stop_ramp_start == 0) {
            stop_ramp_start = p.at;
        }
    }
    EXPECT_LE(stop_ramp_start, 2'510'000);
    EXPECT_EQ(s.back().value, 0);
    EXPECT_LT(s.back().at, 6'000'000) << "idle after the ramp: no more frames";
    EXPECT_EQ(r.the_player->state(), player_state::done) << "the duration ended it";
}

// The player takes a bank's edges 16 at a time: a start press behind 40 edges of another line,
// all pending at one poll, still starts the show on the tick after it.
TEST(Player, AStartBehindABurstOfEdgesIsNotDelayed) {
    const std::string inputs = R"(, "inputs": {"start": {"device": "bench", "line": 0},
                                               "stop": {"device": "bench", "line": 1}})";
    sim_rig r(show_text, rig_text(R"("safe": 0,)", inputs));
    for (int i = 0; i < 40; ++i) { // line 2 (no role) chatters just before the press
        r.inputs.script(1'499'000 + i * 20, 2, i % 2 == 0);
    }
    r.inputs.press(1'499'900, 0, 50'000);
    r.run(3'000'000);
    const auto s = r.series(10);
    ASSERT_FALSE(s.empty());
    EXPECT_GE(s.front().at, 1'499'900);
    EXPECT_LE(s.front().at, 1'500'000) << "homing starts on the tick after the press";
}

TEST(Player, EStopActsWithinOneTickIsLatchedAndNeedsAReset) {
    const std::string inputs = R"(, "inputs": {"estop": {"device": "bench", "line": 2, "debounce_ms": 0},
                                               "reset": {"device": "bench", "line": 3}})";
    sim_rig r(show_text, rig_text(R"("safe": 0, "estop": "off", "off": 0,)", inputs));
    // Trip at 0.8333 s, release at 0.9 s (still latched), reset at 1.5 s.
    r.inputs.press(833'300, 2, 66'700);
    r.inputs.press(1'500'000, 3, 10'000);
    r.run(4'000'000);
    const auto s = r.series(10);
    micros first_off = -1;
    for (const sample_point& p : s) {
        if (p.at >= 833'300 && p.value == 0) {
            first_off = p.at;
            break;
        }
    }
    ASSERT_GE(first_off, 0);
    EXPECT_LE(first_off - 833'300, 10'000) << "within one 10 ms tick";
    for (const sample_point& p : s) {
        if (p.at >= first_off && p.at < 1'500'000) {
            EXPECT_EQ(p.value, 0) << "latched at " << p.at << " (released at 0.9 s, no reset yet)";
        }
    }
    // After the reset (no start input): homing from where it stopped, then the show again.
    bool moved_after_reset = false;
    for (const sample_point& p : s) {
        moved_after_reset = moved_after_reset || (p.at > 1'500'000 && p.value > 0);
    }
    EXPECT_TRUE(moved_after_reset);
    EXPECT_TRUE(r.the_player->estop_tripped());
}

TEST(Player, EStopSafeJumpsToTheSafePoseAndLinesGoOff) {
    const std::string show2 = R"({"keyrig": 1, "name": "t", "channels": [
      {"name": "jaw", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": 50}, {"t": 2, "v": 60}]},
      {"name": "valve", "type": "scalar", "interp": "step", "keys": [{"t": 0, "v": 1}, {"t": 2, "v": 1}]}]})";
    const std::string rig2 = R"({"keyrig_rig": 1, "rate_hz": 200,
      "devices": [{"name": "bench", "type": "sim"}],
      "inputs": {"estop": {"device": "bench", "line": 2, "active": "low", "debounce_ms": 0}},
      "outputs": [{"channel": "jaw", "device": "bench", "register": 10, "safe": 5, "estop": "safe",
                   "map": {"in": [0, 100], "out": [0, 10000]}},
                  {"channel": "valve", "device": "bench", "line": 4, "estop": "off"}]})";
    sim_rig r(show2, rig2);
    r.inputs.script(0, 2, true);          // the e-stop loop is closed (active low) …
    r.inputs.script(1'000'000, 2, false); // … and opens at 1 s
    r.run(3'000'000);
    const auto s = r.series(10);
    micros first_after = -1;
    for (const sample_point& p : s) {
        if (p.at >= 1'000'000) {
            first_after = first_after < 0 ? p.at : first_after;
            EXPECT_EQ(p.value, 500) << "the safe pose at once, no ramp, and kept (latched)";
        }
    }
    ASSERT_GE(first_after, 0) << "frames keep coming in e-stop";
    EXPECT_LE(first_after, 1'005'000) << "within one 5 ms tick";
    const auto& lines = r.line_banks[0]->frames();
    ASSERT_FALSE(lines.empty());
    bool on_before = false;
    for (const auto& f : lines) {
        if (f.at < 1'000'000) {
            on_before = on_before || f.values[0];
        } else {
            EXPECT_FALSE(f.values[0]) << "the valve is off in e-stop";
        }
    }
    EXPECT_TRUE(on_before);
    EXPECT_EQ(r.the_player->state(), player_state::done) << "the duration ended it, still in e-stop";
    EXPECT_EQ(r.the_player->reason(), stop_reason::estop);
}

TEST(Player, ALostDeviceWithPolicyStopEndsInFaultAfterTheStopRamp) {
    sim_rig r(show_text, rig_text(R"("safe": 0,)", "", R"(, "on_fault": "stop", "fault_after_ms": 100)"));
    r.buses[0]->faults(1).add(800'000, 1'000'000, kr::hal::status::timeout); // 200 ms > 100 ms tolerance
    r.run(10'000'000);
    EXPECT_EQ(r.the_player->state(), player_state::fault);
    EXPECT_EQ(r.the_player->reason(), stop_reason::fault);
    const auto d = r.the_player->device(0);
    EXPECT_EQ(d.losses, 1u);
    EXPECT_GE(d.frames.errors, 10u);
    EXPECT_EQ(r.series(10).back().value, 0) << "ramped to the safe pose once the device was back";
}

TEST(Player, ALostDeviceWithPolicyContinueLetsTheShowGoOn) {
    sim_rig r(show_text, rig_text(R"("safe": 0,)", "", R"(, "on_fault": "continue", "fault_after_ms": 100)"));
    r.buses[0]->faults(1).add(1'000'000, 1'300'000, kr::hal::status::disconnected);
    r.run(10'000'000);
    EXPECT_EQ(r.the_player->state(), player_state::done);
    EXPECT_EQ(r.the_player->reason(), stop_reason::show_end);
    EXPECT_EQ(r.the_player->device(0).losses, 1u);
    EXPECT_FALSE(r.the_player->device(0).lost) << "it came back";
}

TEST(Player, EveryTickIsAccountedForAndAStopRequestRamps) {
    sim_rig r(show_text, rig_text());
    std::atomic<bool> stop{false};
    int seconds = 0;
    r.loop->run(stop, 1'200'000, [&](const kr::player::loop_stats&) { ++seconds; });
    EXPECT_EQ(r.the_player->reason(), stop_reason::requested);
    EXPECT_EQ(r.series(10).back().value, 0);
    EXPECT_EQ(r.loop->stats().late, 0u) << "virtual time is never late";
    EXPECT_EQ(r.loop->stats().missed, 0u);
    EXPECT_GE(seconds, 2);
}

// A clock that wakes late once: 35 ms past the deadline of the tick at 0.5 s.
class late_once_clock final : public kr::hal::monotonic_clock {
    micros m_now = 0;
    bool m_done = false;
    micros do_now() const noexcept override { return m_now; }
    kr::hal::status do_sleep_until(micros deadline) noexcept override {
        m_now = std::max(m_now, deadline);
        if (!m_done && deadline >= 500'000) {
            m_now += 35'000;
            m_done = true;
        }
        return kr::hal::status::ok;
    }
};

TEST(Player, ALateWakeUpSkipsTheMissedTicksAndKeepsTheShowOnTime) {
    sim_rig r(show_text, rig_text(""));
    late_once_clock late;
    kr::player::tick_loop loop(late, *r.the_player, 100);
    std::atomic<bool> stop{false};
    loop.run(stop, 0, {});
    EXPECT_EQ(loop.stats().missed, 3u) << "35 ms late at 10 ms per tick";
    EXPECT_EQ(loop.stats().late, 1u);
    EXPECT_EQ(loop.stats().max_lateness, 35'000) << "against the deadline missed, not the tick run instead";
    EXPECT_EQ(loop.stats().histogram.counts[8], 1u) << "35 ms lands in the ≥ 10 ms bucket";
    EXPECT_EQ(loop.stats().lateness.max, 35'000);
    EXPECT_EQ(loop.stats().lateness.at_least(1000), 1u) << "the one late wake-up, against its own deadline";
    EXPECT_EQ(loop.stats().lateness.total, loop.stats().ticks) << "every wake-up recorded";
    // Three ticks fewer, and still 2 s of show plus the stop: the show kept its time.
    EXPECT_EQ(r.the_player->state(), player_state::done);
}

// A clock whose tick work takes 40 µs (every read after a wake-up is 40 µs later), and one
// tick 900 µs: the work histogram says so, apart from when the ticks woke.
class working_clock final : public kr::hal::monotonic_clock {
    mutable micros m_now = 0;
    mutable int m_reads = 0;
    int m_ticks = 0;
    micros do_now() const noexcept override {
        ++m_reads;
        if (m_reads == 2) { // the read after the wake-up's: the work done
            m_now += m_ticks == 150 ? 900 : 40;
        }
        return m_now;
    }
    kr::hal::status do_sleep_until(micros deadline) noexcept override {
        m_now = std::max(m_now, deadline);
        m_reads = 0;
        ++m_ticks;
        return kr::hal::status::ok;
    }
};

TEST(Player, EachTicksOwnWorkIsMeasuredFromItsWakeUp) {
    sim_rig r(show_text, rig_text(""));
    working_clock clock;
    kr::player::tick_loop loop(clock, *r.the_player, 100);
    std::atomic<bool> stop{false};
    loop.run(stop, 0, {});
    const kr::player::us_histogram& w = loop.stats().work;
    EXPECT_EQ(w.total, loop.stats().ticks);
    EXPECT_EQ(w.max, 900);
    EXPECT_EQ(w.percentile(50), 40);
    EXPECT_EQ(w.percentile(99), 40) << "one in " << w.total << " is above the 99th percentile";
    EXPECT_EQ(w.percentile(100), 900);
    EXPECT_EQ(w.at_least(100), 1u);
}

TEST(UsHistogram, PercentilesAreTheUpperEdgeOfTheirBucketAndNeverBelowTheTruth) {
    kr::player::us_histogram h;
    // 1 … 1000 µs once each: the true 99th percentile (nearest rank) is 990 µs, in the
    // 990–999 µs bucket; the median 500 in 500–509.
    for (micros v = 1; v <= 1000; ++v) {
        h.add(v);
    }
    EXPECT_EQ(h.percentile(99), 999);
    EXPECT_EQ(h.percentile(50), 509);
    EXPECT_EQ(h.percentile(100), 1000);
    EXPECT_EQ(h.at_least(1000), 1u);
    EXPECT_EQ(h.at_least(100), 901u);
    // Fine below 100 µs: exact.
    kr::player::us_histogram f;
    for (micros v : {3, 7, 7, 7, 42}) {
        f.add(v);
    }
    EXPECT_EQ(f.percentile(50), 7);
    EXPECT_EQ(f.percentile(99), 42);
    // Beyond 100 ms: the maximum stands for the last bucket.
    kr::player::us_histogram g;
    g.add(250'000);
    EXPECT_EQ(g.percentile(99), 250'000);
    EXPECT_EQ(g.at_least(1000), 1u);
    EXPECT_EQ(kr::player::us_histogram{}.percentile(99), 0);
}

} // namespace

// The mapping the player runs: an RGB output's gamma and a pan-tilt head's continuity, through
// the player to the bus, against values worked from the rig's definitions by hand.
TEST(PlayerMapping, RgbComponentsReachTheBusThroughTheirGamma) {
    const std::string show = R"({"keyrig": 1, "name": "eyes", "channels": [
      {"name": "eyes", "type": "vec3", "interp": "step", "keys": [{"t": 0, "v": [0.5, 1.0, 0.25]}, {"t": 0.1, "v": [0.5, 1.0, 0.25]}]}]})";
    const std::string rig = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
      "outputs": [{"channel": "eyes", "device": "bench", "registers": [20, 21, 22], "gamma": 2.2,
                   "map": {"in": [0, 1], "out": [0, 10000]}}]})";
    sim_rig r(show, rig);
    r.run();
    // 0.5^2.2 = 0.217638, 1^2.2 = 1, 0.25^2.2 = 0.047366, each ×10000 and rounded.
    EXPECT_EQ(r.series(20).back().value, 2176);
    EXPECT_EQ(r.series(21).back().value, 10000);
    EXPECT_EQ(r.series(22).back().value, 474);
}

TEST(PlayerMapping, APanTiltHeadTurnsOnThroughHalfATurnNotBack) {
    // Yaw 170° → 190° (written −170°): the short way is on through 180°, not back by 340°.
    const std::string show = R"({"keyrig": 1, "name": "head", "channels": [
      {"name": "head", "type": "quat", "interp": "slerp",
       "keys": [{"t": 0, "euler": {"order": "ZYX", "deg": [170, 0, 0]}}, {"t": 0.2, "euler": {"order": "ZYX", "deg": [-170, 0, 0]}}]}]})";
    const std::string rig = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
      "outputs": [{"channel": "head", "device": "bench", "axes": {"pan": "Z", "tilt": "Y"},
                   "pan": {"register": 1, "format": "s16", "map": {"in": [-180, 180], "out": [-1800, 1800]}},
                   "tilt": {"register": 2, "format": "s16", "map": {"in": [-90, 90], "out": [-900, 900]}}}]})";
    sim_rig r(show, rig);
    r.run();
    const auto pan = r.series(1);
    ASSERT_FALSE(pan.empty());
    EXPECT_EQ(pan.front().value, 1700); // 170° at 10 words a degree
    int previous = pan.front().value;
    for (const sample_point& p : pan) {
        const int v = static_cast<std::int16_t>(static_cast<std::uint16_t>(p.value));
        EXPECT_GE(v, previous) << "the pan only turns one way";
        previous = v;
    }
    EXPECT_EQ(previous, 1900) << "it ends at 190° (the map is linear past its ends), not wrapped to −170°";
}
