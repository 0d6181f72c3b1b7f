// keyrig sim: the actuator models against their definitions (speed from the data sheet's
// s/60°, deadband, resolution; a valve's minimum times), a run in virtual time that flags where
// a servo cannot keep up exactly where the physics says, and the files a person reads.
#include <gtest/gtest.h>

#include <filesystem>
#include <algorithm>
#include <fstream>
#include <sstream>

#include "kr/sim/actuator_models.hpp"
#include "kr/sim/report.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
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
