// keyrig sim: the actuator models against their definitions (speed from the data sheet's
// s/60°, deadband, resolution; a valve's minimum times), a run in virtual time that flags where
// a servo cannot keep up exactly where the physics says, and the files a person reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/sim/actuator_models.hpp"
#include "kr/sim/report.hpp"
#include "kr/sim/sim_run.hpp"

namespace {
using namespace kr;

rig::register_target servo_target() {
    rig::register_target t;
    t.map = {0, 180, 500, 2500}; // 180° over 2000 µs: 11.11 µs per degree
    return t;
}

TEST(ServoModel, MovesAtTheDataSheetSpeed) {
    const rig::register_target t = servo_target();
    rig::actuator_model m;
    m.seconds_per_60deg = 0.1; // 600°/s
    sim::servo_model servo(t, m);
    servo.reset(0);
    const double dt = 0.01, pulse_90 = 500 + 90 * 2000.0 / 180;
    int ticks = 0;
    while (servo.position() < 90 - 1e-9 && ticks < 1000) {
        const double before = servo.position();
        servo.step(pulse_90, dt);
        EXPECT_LE(servo.position() - before, 600 * dt + 1e-9);
        ++ticks;
    }
    EXPECT_EQ(ticks, 15) << "90° at 600°/s is 0.15 s";
    EXPECT_NEAR(servo.position(), 90, 1e-9);
}

TEST(ServoModel, IgnoresCommandsInsideItsDeadbandAndQuantizesPulses) {
    const rig::register_target t = servo_target();
    rig::actuator_model m;
    m.deadband_us = 8;   // ±4 µs = ±0.36°
    m.resolution_us = 2; // pulses to the nearest 2 µs
    sim::servo_model servo(t, m);
    servo.reset(90);
    const double centre = 1500;
    servo.step(centre + 3, 0.01); // 0.27°: inside the deadband
    EXPECT_EQ(servo.position(), 90);
    servo.step(centre + 20.9, 0.01); // quantized to 1520 µs = 91.8°
    EXPECT_NEAR(servo.position(), 90 + 20 * 180.0 / 2000, 1e-9);
}

TEST(ValveModel, PulsesShorterThanTheMinimumDoNotActuate) {
    rig::actuator_model m;
    m.min_on_ms = 30;
    m.min_off_ms = 50;
    sim::valve_model v(m);
    const double dt = 0.01;
    for (int i = 0; i < 2; ++i) {
        EXPECT_FALSE(v.step(true, dt)) << "20 ms on < 30 ms";
    }
    EXPECT_FALSE(v.step(false, dt));
    for (int i = 0; i < 2; ++i) {
        v.step(true, dt);
    }
    EXPECT_TRUE(v.step(true, dt)) << "on for 30 ms";
    for (int i = 0; i < 4; ++i) {
        EXPECT_TRUE(v.step(false, dt)) << "off for " << (i + 1) * 10 << " ms < 50 ms";
    }
    EXPECT_FALSE(v.step(false, dt));
}

const char* step_show = R"({"keyrig": 1, "name": "step", "channels": [
  {"name": "arm", "type": "scalar", "interp": "step", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 90}, {"t": 2, "v": 90}]},
  {"name": "puff", "type": "scalar", "interp": "step", "keys": [{"t": 0, "v": 0}, {"t": 0.5, "v": 1}, {"t": 0.52, "v": 0}, {"t": 2, "v": 0}]}]})";
const char* step_rig = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
  "outputs": [{"channel": "arm", "device": "bench", "register": 1, "map": {"in": [0, 180], "out": [500, 2500]},
               "actuator": {"type": "servo", "seconds_per_60deg": 0.1, "deadband_us": 0, "tracking_error": 5}},
              {"channel": "puff", "device": "bench", "line": 4, "actuator": {"type": "valve", "min_on_ms": 40}}]})";

struct run_fixture {
    show::show_model show;
    rig::rig_model rig;
    sim::sim_result result;
    run_fixture(const char* show_text, const char* rig_text) {
        auto s = show::load_show_text(show_text, "s.json");
        auto r = rig::load_rig_text(rig_text, "r.json");
        EXPECT_TRUE(s.show && r.rig) << (r.problems.empty() ? "" : r.problems[0].to_string());
        show = *s.show;
        rig = *r.rig;
        result = sim::run_sim(show, rig, {});
    }
};

TEST(SimRun, FlagsWhereTheServoCannotKeepUp) {
    run_fixture f(step_show, step_rig);
    const sim::sim_result& r = f.result;
    ASSERT_EQ(r.axes.size(), 1u);
    EXPECT_EQ(r.axes[0].actuator, rig::actuator_kind::servo);
    // The show steps 0 → 90° at 1 s: the envelope (no limits) jumps; the servo moves 6° per
    // 10 ms tick (600°/s), starting in that tick, so after n ticks it is 90 − 6n behind: more
    // than 5° for n = 1 … 14.
    const auto spans = sim::tracking_spans(r.axes[0]);
    ASSERT_EQ(spans.size(), 1u);
    EXPECT_NEAR(r.show_time[spans[0].first], 1.0, 1e-9);
    EXPECT_EQ(spans[0].last - spans[0].first + 1, 14u);
    // The valve: a 20 ms puff is shorter than its 40 ms minimum: the line switched, the valve did not.
    ASSERT_EQ(r.digitals.size(), 1u);
    bool line_on = false, valve_on = false;
    for (std::size_t i = 0; i < r.time.size(); ++i) {
        line_on = line_on || r.digitals[0].level[i];
        valve_on = valve_on || r.digitals[0].modelled[i];
    }
    EXPECT_TRUE(line_on);
    EXPECT_FALSE(valve_on);
}

TEST(SimRun, ATenMinuteShowRunsInVirtualTime) {
    const char* long_show = R"({"keyrig": 1, "name": "long", "channels": [
      {"name": "arm", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": 0}, {"t": 300, "v": 90}, {"t": 600, "v": 0}]}]})";
    const char* arm_rig = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
      "outputs": [{"channel": "arm", "device": "bench", "register": 1, "map": {"in": [0, 180], "out": [500, 2500]}}]})";
    run_fixture f(long_show, arm_rig);
    EXPECT_GE(f.result.time.size(), 60'000u);
    EXPECT_NEAR(f.result.time.back(), 600, 0.05);
    EXPECT_EQ(f.result.loop.late, 0u) << "virtual time is never late";
}

// A Modbus device in keyrig sim: the real Modbus sink and worker over a simulated slave.
const char* ramp_show = R"({"keyrig": 1, "name": "ramp", "channels": [
  {"name": "arm", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": 0}, {"t": 2, "v": 100}]}]})";
std::string modbus_rig(const std::string& sim_settings, const std::string& policy = "continue") {
    return R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "board", "type": "modbus-tcp", "host": "127.0.0.1",
      "timeout_ms": 40, "fault_after_ms": 200, "on_fault": ")" +
           policy + R"(", "sim": )" + sim_settings + R"(}],
      "outputs": [{"channel": "arm", "device": "board", "register": 7, "map": {"in": [0, 100], "out": [0, 10000]}}]})";
}

struct bus_run {
    sim::sim_result result;
    std::vector<std::int64_t> ticks; ///< the tick of every request the slave accepted
    std::vector<int> words;
    explicit bus_run(const std::string& rig_text) {
        auto s = show::load_show_text(ramp_show, "s.json");
        auto r = rig::load_rig_text(rig_text, "r.json");
        EXPECT_TRUE(s.show && r.rig) << (r.problems.empty() ? "" : r.problems[0].to_string());
        if (!s.show || !r.rig) {
            return;
        }
        sim::sim_options o;
        o.bus_write = [&](std::size_t, std::int64_t tick, double, const hal::sim::recorded_write& w) {
            ticks.push_back(tick);
            words.push_back(w.values.at(0));
        };
        result = sim::run_sim(*s.show, *r.rig, o);
    }
};

TEST(SimModbus, AFastSlaveGetsEveryFrameAndTheTraceIsWhatItHolds) {
    bus_run b(modbus_rig(R"({"request_ms": 0.5})"));
    const sim::sim_result& r = b.result;
    ASSERT_EQ(b.ticks.size(), r.time.size()) << "one request per tick";
    for (std::size_t k = 0; k < b.ticks.size(); ++k) {
        ASSERT_EQ(b.ticks[k], static_cast<std::int64_t>(k));
        // Tick 0 homes to the first frame; tick k ≥ 1 shows show time (k − 1)/100 s: 100 units
        // over 2 s, mapped ×100, is 50·(k − 1) words, until the end.
        const int show_tick = k == 0 ? 0 : static_cast<int>(k) - 1;
        EXPECT_EQ(b.words[k], std::min<int>(10000, 50 * show_tick));
        EXPECT_EQ(r.axes[0].device[k], b.words[k]) << "the trace shows what the slave holds";
    }
    EXPECT_EQ(r.devices[0].frames.dropped, 0u);
}

TEST(SimModbus, ASlowSlaveCostsFramesNotTicks) {
    // 25 ms a request at 100 Hz: the worker is busy for three ticks, the mailbox keeps only the
    // newest frame, so the slave sees every third tick's frame and the rest are replaced.
    bus_run b(modbus_rig(R"({"request_ms": 25})"));
    const sim::sim_result& r = b.result;
    ASSERT_GT(b.ticks.size(), 50u);
    for (std::size_t i = 1; i + 1 < b.ticks.size(); ++i) {
        EXPECT_EQ(b.ticks[i] - b.ticks[i - 1], 3) << "the newest frame when the bus is free again";
    }
    EXPECT_EQ(b.words.back(), 10000) << "at release the last frame (the final pose) still goes out";
    EXPECT_EQ(r.loop.late, 0u);
    const player::sink_counters c = r.devices[0].frames;
    EXPECT_EQ(c.written, b.ticks.size());
    EXPECT_EQ(c.written + c.dropped, c.published);
    EXPECT_GT(c.dropped, c.written) << "two of every three frames replaced";
    // Between writes the slave holds the older frame: the trace lags the envelope.
    EXPECT_EQ(r.axes[0].device[1], r.axes[0].device[0]);
}

TEST(SimModbus, ADisconnectedSlaveIsLostAndFoundAgain) {
    bus_run b(modbus_rig(R"({"faults": [{"from": 0.5, "to": 1.0, "kind": "disconnected"}]})"));
    const sim::sim_result& r = b.result;
    for (std::size_t i = 0; i < b.ticks.size(); ++i) {
        const double t = static_cast<double>(b.ticks[i]) / 100;
        EXPECT_FALSE(t >= 0.5 && t < 1.0)
            << "nothing reaches the slave while the link is down (tick " << b.ticks[i] << ")";
    }
    EXPECT_TRUE(std::any_of(b.ticks.begin(), b.ticks.end(), [](std::int64_t k) { return k > 110; }))
        << "the worker reconnects after the window";
    EXPECT_EQ(r.devices[0].losses, 1u) << "lost once: 500 ms without a frame is beyond its 200 ms";
    EXPECT_FALSE(r.devices[0].lost);
    EXPECT_EQ(r.final_state, player::player_state::done) << "policy continue: the show went on";
}

TEST(SimModbus, TimeoutsPastTheToleranceStopTheShowUnderPolicyStop) {
    bus_run b(modbus_rig(R"({"faults": [{"from": 0.5, "to": 1.5, "kind": "timeout"}]})", "stop"));
    const sim::sim_result& r = b.result;
    EXPECT_EQ(r.final_state, player::player_state::fault);
    EXPECT_EQ(r.reason, player::stop_reason::fault);
    EXPECT_GT(r.devices[0].frames.errors, 0u) << "the timeouts are counted";
    // A timed-out request holds the bus for the 40 ms response timeout: a few attempts per window.
    EXPECT_LT(r.devices[0].frames.errors, 30u);
}

TEST(SimReport, WritesTheTraceTheReportAndThePlots) {
    run_fixture f(step_show, step_rig);
    const std::string dir = ::testing::TempDir() + "/keyrig-sim-report";
    std::filesystem::remove_all(dir);
    sim::write_trace_csv(f.result, dir + "-trace.csv");
    const auto files = sim::write_report(f.result, f.show, "step", dir);
    // trace.csv: a header and one row per tick and output.
    std::ifstream trace(dir + "-trace.csv");
    std::string header;
    std::getline(trace, header);
    EXPECT_EQ(header, "tick,time_s,show_time_s,state,output,sampled,envelope,device,actuator");
    std::size_t rows = 0;
    for (std::string line; std::getline(trace, line);) {
        ++rows;
    }
    EXPECT_EQ(rows, f.result.time.size() * 2);
    // report.html: self-contained (no scripts, no external references), a plot per output with
    // non-empty lines, key markers, the tracking band and the summary table.
    ASSERT_FALSE(files.empty());
    std::ifstream in(files.front());
    std::stringstream html;
    html << in.rdbuf();
    const std::string h = html.str();
    EXPECT_EQ(h.find("<script"), std::string::npos);
    EXPECT_EQ(h.find("http://"), h.find("http://www.w3.org/2000/svg"));
    EXPECT_EQ(h.find("https://"), std::string::npos);
    // (Plain searches: GCC 12's <regex> trips -Wmaybe-uninitialized in the sanitizer build.)
    auto count = [&](const std::string& needle) {
        std::size_t n = 0;
        for (std::size_t at = h.find(needle); at != std::string::npos; at = h.find(needle, at + 1)) {
            ++n;
        }
        return n;
    };
    EXPECT_EQ(count("class=\"plot\" data-output=\"arm\""), 1u);
    EXPECT_EQ(count("class=\"plot\" data-output=\"puff\""), 1u);
    const std::string line = "class=\"envelope\" points=\"";
    const std::size_t at = h.find(line);
    ASSERT_NE(at, std::string::npos);
    const std::string points = h.substr(at + line.size(), h.find('"', at + line.size()) - at - line.size());
    EXPECT_GT(std::count(points.begin(), points.end(), ','), 10) << "a line with points";
    EXPECT_NE(h.find("class=\"tracking\""), std::string::npos);
    EXPECT_NE(h.find("class=\"key\""), std::string::npos);
    EXPECT_NE(h.find("<table id=\"summary\">"), std::string::npos);
    EXPECT_EQ(files.size(), 3u) << "report.html and two SVG plots";
    EXPECT_TRUE(std::filesystem::exists(dir + "/plots/arm.svg"));
}

} // namespace

namespace {

// The fixed-point player (what `keyrig compile --rig` firmware runs, and `keyrig sim --numeric
// fixed` shows) against the double one on the example show and rig: the same states tick by
// tick, and every register word within the rounding Q16.16 adds — 1 µs on the servos, 3 of
// 65535 on the LEDs (gamma from a table) —, the envelope within 0.01 channel units.
TEST(SimFixedPoint, TheQ16PlayerSendsTheDoublePlayersWordsWithinItsRounding) {
    const auto shown = show::load_show_file(std::string(KR_EXAMPLES_DIR) + "/animatronic-head.json");
    const auto rigged = rig::load_rig_file(std::string(KR_EXAMPLES_DIR) + "/animatronic-head.rig.json");
    ASSERT_TRUE(shown.show && rigged.rig);
    sim::sim_options o;
    const sim::sim_result d = sim::run_sim(*shown.show, *rigged.rig, o);
    o.play.fixed_point = true;
    const sim::sim_result f = sim::run_sim(*shown.show, *rigged.rig, o);
    // The last approach to the safe pose may settle a tick apart (rounding in the last µ-steps).
    ASSERT_LE(std::max(d.time.size(), f.time.size()) - std::min(d.time.size(), f.time.size()), 2u);
    ASSERT_EQ(d.axes.size(), f.axes.size());
    EXPECT_EQ(f.final_state, player::player_state::done);
    double worst_envelope = 0;
    const std::size_t ticks = std::min(d.time.size(), f.time.size()) - 2;
    for (std::size_t k = 0; k < ticks; ++k) {
        ASSERT_EQ(d.state[k], f.state[k]) << "tick " << k;
        for (std::size_t a = 0; a < d.axes.size(); ++a) {
            const bool led = d.axes[a].name.rfind("eye_rgb.", 0) == 0;
            EXPECT_LE(std::abs(d.axes[a].device[k] - f.axes[a].device[k]), led ? 3 : 1)
                << d.axes[a].name << " at tick " << k;
            worst_envelope = std::max(worst_envelope, std::abs(d.axes[a].position[k] - f.axes[a].position[k]));
        }
        for (std::size_t i = 0; i < d.digitals.size(); ++i) {
            EXPECT_EQ(d.digitals[i].level[k], f.digitals[i].level[k]) << d.digitals[i].name << " at tick " << k;
        }
    }
    EXPECT_LT(worst_envelope, 0.01);
    // The fixed-point run is not the double one by accident: its envelope differs somewhere.
    EXPECT_GT(worst_envelope, 0.0);
}

} // namespace
