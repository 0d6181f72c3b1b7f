// keyrig sim: the actuator models against their definitions (speed from the data sheet's
// s/60°, deadband, resolution; a valve's minimum times), a run in virtual time that flags where
// a servo cannot keep up exactly where the physics says, and the files a person reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kr/core/motion/lookahead_ring.hpp"
#include "kr/core/motion/motion_limiter.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/sim/actuator_models.hpp"
#include "kr/sim/report.hpp"
#include "kr/sim/sim_run.hpp"
#include "support/test_rng.hpp"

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
    /// Every tick kept (max_trace_points 0), unless `options` says otherwise.
    run_fixture(const char* show_text, const char* rig_text, sim::sim_options options = every_tick()) {
        auto s = show::load_show_text(show_text, "s.json");
        auto r = rig::load_rig_text(rig_text, "r.json");
        EXPECT_TRUE(s.show && r.rig) << (r.problems.empty() ? "" : r.problems[0].to_string());
        show = *s.show;
        rig = *r.rig;
        result = sim::run_sim(show, rig, options);
    }
    static sim::sim_options every_tick() {
        sim::sim_options o;
        o.max_trace_points = 0;
        return o;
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

// A long run keeps a bounded number of points (trace_recorder.hpp) and hides no worst case: the
// same run with every tick kept is the reference, point by point and for the whole-run figures.
TEST(SimRun, ALongRunKeepsBoundedPointsAndEveryWorstCase) {
    sim::sim_options every = run_fixture::every_tick();
    every.play.loops = 9;
    sim::sim_options bounded = every;
    bounded.max_trace_points = 40;
    const run_fixture full(step_show, step_rig, every), few(step_show, step_rig, bounded);
    const sim::sim_result &f = full.result, &d = few.result;
    ASSERT_EQ(f.stride, 1);
    ASSERT_EQ(static_cast<std::int64_t>(f.time.size()), f.ticks);
    EXPECT_EQ(d.ticks, f.ticks);
    EXPECT_GT(d.stride, 1);
    EXPECT_LE(d.time.size(), 2 * bounded.max_trace_points) << "points, whatever the length of the run";
    ASSERT_EQ(static_cast<std::int64_t>(d.time.size()), (f.ticks + d.stride - 1) / d.stride);
    const sim::axis_trace &fa = f.axes[0], &da = d.axes[0];
    EXPECT_EQ(da.peak_speed, fa.peak_speed);
    EXPECT_EQ(da.peak_error, fa.peak_error);
    EXPECT_EQ(da.lagging_ticks, fa.lagging_ticks);
    EXPECT_GT(fa.lagging_ticks, 0);
    EXPECT_EQ(d.digitals[0].mismatched_ticks, f.digitals[0].mismatched_ticks);
    EXPECT_GT(f.digitals[0].mismatched_ticks, 0);
    for (std::size_t j = 0; j < d.time.size(); ++j) {
        // Point j: ticks [j·stride, (j+1)·stride) — their last tick's values, their worst cases.
        const auto first = j * static_cast<std::size_t>(d.stride);
        const auto last = std::min(first + static_cast<std::size_t>(d.stride), f.time.size()) - 1;
        ASSERT_EQ(d.time[j], f.time[last]) << j;
        ASSERT_EQ(da.position[j], fa.position[last]) << j;
        ASSERT_EQ(da.modelled[j], fa.modelled[last]) << j;
        bool hit = false, mismatch = false;
        double worst = 0;
        for (std::size_t k = first; k <= last; ++k) {
            hit = hit || fa.limit_hit[k] != 0;
            mismatch = mismatch || f.digitals[0].level[k] != f.digitals[0].modelled[k];
            worst = std::max(worst, std::abs(fa.modelled[k] - fa.position[k]));
        }
        ASSERT_EQ(da.limit_hit[j] != 0, hit) << j;
        ASSERT_EQ(d.digitals[0].mismatch[j] != 0, mismatch) << j;
        ASSERT_EQ(da.worst_error[j], worst) << j;
    }
    // Every lagging tick lies in a flagged point.
    const auto spans = sim::tracking_spans(da);
    std::int64_t covered = 0;
    for (const auto& sp : spans) {
        for (std::size_t k = sp.first * static_cast<std::size_t>(d.stride);
             k < std::min((sp.last + 1) * static_cast<std::size_t>(d.stride), f.time.size()); ++k) {
            covered += std::abs(fa.modelled[k] - fa.position[k]) > fa.tracking_threshold ? 1 : 0;
        }
    }
    EXPECT_EQ(covered, fa.lagging_ticks);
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
        o.max_trace_points = 0;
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
    const std::string dir = ::testing::TempDir() + "/keyrig-sim-report";
    std::filesystem::remove_all(dir);
    std::ofstream trace_out(dir + "-trace.csv");
    sim::sim_options o = run_fixture::every_tick();
    o.trace_csv = &trace_out;
    run_fixture f(step_show, step_rig, o);
    trace_out.close();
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
    o.max_trace_points = 0;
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

namespace {

// The look-ahead envelope through the whole player (sampling ahead, loops, --from, --speed, the
// stop ramp): random shows and limits, in double and Q16.16, every tick, against the
// definitions (not the limiter). See tests/core/portable/lookahead_test.cpp for the
// envelope alone over many more cases, on every target.
void random_player_property(bool fixed, std::uint64_t seed, int shows) {
    kr::test::test_rng r(seed);
    static const int rates[] = {50, 100, 250, 500, 1000};
    static const char* interps[] = {"linear", "step", "bezier", "ease", "catmull_rom"};
    static const char* eases[] = {"sine", "cubic", "back", "elastic", "bounce"};
    int checked_ticks = 0;
    for (int n = 0; n < shows; ++n) {
        std::ostringstream show;
        show.precision(17);
        show << R"({"keyrig": 1, "channels": [{"name": "a", "type": "scalar", "keys": [)";
        double t = 0;
        const int keys = 2 + r.below(6);
        for (int k = 0; k < keys; ++k) {
            const char* interp = interps[r.below(5)];
            show << (k ? ", " : "") << R"({"t": )" << t << R"(, "v": )" << r.uniform(-100, 100) << R"(, "interp": ")"
                 << interp << "\"";
            if (std::string(interp) == "ease") {
                show << R"(, "ease": {"type": ")" << eases[r.below(5)] << R"(", "mode": "in_out"})";
            }
            show << "}";
            t += r.uniform(0.02, 0.6);
        }
        show << "]}]}";
        const int mode = n % 4; // speed only, acceleration only, both, neither
        const double vmax = (mode == 0 || mode == 2) ? r.uniform(20, 400) : 0;
        const double a = (mode == 1 || mode == 2) ? r.uniform(100, 4000) : 0;
        const bool limited = r.below(2) == 0;
        const double low = r.uniform(-110, -20), high = r.uniform(20, 110);
        const bool safe = r.below(2) == 0;
        const int rate = rates[r.below(5)];
        std::ostringstream rig;
        rig.precision(17);
        rig << R"({"keyrig_rig": 1, "rate_hz": )" << rate
            << R"(, "devices": [{"name": "b", "type": "sim"}], "outputs": [{"channel": "a", "device": "b", "register": 1, "format": "f32")";
        if (limited) {
            rig << R"(, "limits": {"min": )" << low << R"(, "max": )" << high << "}";
        }
        if (vmax > 0) {
            rig << R"(, "max_speed": )" << vmax;
        }
        if (a > 0) {
            rig << R"(, "max_acceleration": )" << a;
        }
        if (safe) {
            rig << R"(, "safe": 0)";
        }
        rig << "}]}";
        auto s = show::load_show_text(show.str(), "random.json");
        auto rg = rig::load_rig_text(rig.str(), "random.rig.json");
        ASSERT_TRUE(s.show && rg.rig) << show.str() << "\n"
                                      << rig.str() << "\n"
                                      << (s.problems.empty() ? "" : s.problems[0].to_string())
                                      << (rg.problems.empty() ? "" : rg.problems[0].to_string());
        player::player_options o;
        o.fixed_point = fixed;
        o.loops = 1 + r.below(2);
        o.from_s = r.below(3) == 0 ? r.uniform(0, t / 2) : 0;
        o.speed = r.below(3) == 0 ? r.uniform(0.5, 2) : 1;
        // The player alone, ticked in virtual time (no device: what it computes is the subject).
        player::triggers no_inputs;
        player::player p(*s.show, *rg.rig, {}, no_inputs, o, rate);
        struct {
            std::vector<double> target, position;
        } ax;
        for (std::int64_t k = 0; !p.finished() && k < 200'000; ++k) {
            p.tick(k, core::tick_time(k, rate));
            const player::axis_detail d = p.detail(0);
            ax.target.push_back(d.target);
            ax.position.push_back(d.position);
        }
        ASSERT_TRUE(p.finished()) << "state " << player::to_string(p.state()) << " target " << ax.target.back()
                                  << " position " << ax.position.back() << " before "
                                  << ax.position[ax.position.size() - 2] << " loops " << o.loops << " from " << o.from_s
                                  << " speed " << o.speed << "\n"
                                  << show.str() << "\n"
                                  << rig.str();
        const double dt = fixed ? core::q16_16::from_double(1.0 / rate).to_double() : 1.0 / rate;
        // The top speed the rig builder gives the axis (docs/player.md, "The look-ahead").
        const double top =
            vmax > 0 ? (a > 0 ? std::min(vmax, a * player::max_lookahead_s) : vmax) : a * player::default_lookahead_s;
        const int horizon = core::lookahead_ticks(top, a, rate);
        const double lsb = fixed ? 1.0 / 65536 : 1e-9;
        const double pos_slack = 64 * lsb, v_slack = 16 * lsb / dt;
        const double vmax_t = fixed ? core::q16_16::from_double(top).to_double() : top;
        const double a_t = fixed ? core::q16_16::from_double(a).to_double() : a;
        auto clamped = [&](double v) { return limited ? std::clamp(v, low, high) : v; };
        const std::size_t ticks = ax.position.size();
        // The band of each tick, min and max of the clamped targets over k − N … k + N, by
        // sliding-window extremes (monotonic queues of tick indices).
        std::vector<double> band_lo(ticks), band_hi(ticks);
        {
            std::deque<std::size_t> low_q, high_q;
            std::size_t entered = 0;
            for (std::size_t k = 0; k < ticks; ++k) {
                for (; entered < ticks && entered <= k + static_cast<std::size_t>(horizon); ++entered) {
                    const double v = clamped(ax.target[entered]);
                    while (!low_q.empty() && clamped(ax.target[low_q.back()]) >= v) {
                        low_q.pop_back();
                    }
                    while (!high_q.empty() && clamped(ax.target[high_q.back()]) <= v) {
                        high_q.pop_back();
                    }
                    low_q.push_back(entered);
                    high_q.push_back(entered);
                }
                const std::size_t first = k >= static_cast<std::size_t>(horizon) ? k - horizon : 0;
                while (low_q.front() < first) {
                    low_q.pop_front();
                }
                while (high_q.front() < first) {
                    high_q.pop_front();
                }
                band_lo[k] = clamped(ax.target[low_q.front()]);
                band_hi[k] = clamped(ax.target[high_q.front()]);
            }
        }
        double v_prev = 0;
        for (std::size_t k = 1; k < ticks; ++k) {
            const double x = ax.position[k], x_prev = ax.position[k - 1];
            const double v = (x - x_prev) / dt;
            const double lo = band_lo[k], hi = band_hi[k];
            const std::string what = "show " + std::to_string(n) + " tick " + std::to_string(k) + " of " +
                                     std::to_string(ticks) + ": x " + std::to_string(x) + " from " +
                                     std::to_string(x_prev) + ", target " + std::to_string(ax.target[k]) + ", loops " +
                                     std::to_string(o.loops) + " from_s " + std::to_string(o.from_s) + " speed " +
                                     std::to_string(o.speed) + "\n" + show.str() + "\n" + rig.str();
            if (limited) {
                ASSERT_GE(x, low - pos_slack) << what;
                ASSERT_LE(x, high + pos_slack) << what;
            }
            if (vmax > 0 || a > 0) {
                ASSERT_LE(std::abs(v), vmax_t + v_slack) << what;
            }
            if (a > 0 && k >= 2) {
                ASSERT_LE(std::abs(v - v_prev), a_t * dt + 2 * v_slack) << what;
            }
            if (a > 0) { // without an acceleration limit the envelope lands on its target
                ASSERT_FALSE(x > x_prev + pos_slack && x > hi + pos_slack) << what << "\nabove " << hi;
                ASSERT_FALSE(x < x_prev - pos_slack && x < lo - pos_slack) << what << "\nbelow " << lo;
            }
            v_prev = v;
            ++checked_ticks;
        }
    }
    EXPECT_GT(checked_ticks, shows * 50);
}

TEST(PlayerLookahead, RandomShowsKeepTheLimitsAndNeverOvershootInDouble) { random_player_property(false, 11, 1000); }
TEST(PlayerLookahead, RandomShowsKeepTheLimitsAndNeverOvershootInQ16) { random_player_property(true, 12, 1000); }
// Seeds whose shows broke the Q16 envelope before its braking curve kept a margin
// (motion_limiter.hpp, braking_speed): a long braking at the full limit, a hair above the
// curve, landed beyond the acceleration limit (19, 22) or overshot its target (18).
TEST(PlayerLookahead, RandomShowsKeepTheLimitsInQ16WhereTheyBrakeLong) {
    for (const std::uint64_t seed : {18u, 19u, 22u}) {
        SCOPED_TRACE(seed);
        random_player_property(true, seed, 1000);
    }
}

// The player's look-ahead through the whole player, against its definition: each playing tick
// the envelope brakes for the lowest and highest target over the next N ticks, N from the
// rig's limits (docs/player.md), and for the target itself while homing and stopping. The
// reference is the envelope stepped here with those bounds, on the targets the player
// reported; random shows that start moving at once, at every rate, in double and Q16.16, tick
// for tick. A look-ahead that is shorter at the start of a play (sampling fewer ticks on the
// first one) or stale brakes differently and fails it; and homing, not the first playing tick,
// samples the play's first look-ahead (player_core.cpp: prefill_lookahead).
template <typename T>
void lookahead_moves_as_defined(std::uint64_t seed, int shows) {
    kr::test::test_rng r(seed);
    static const int rates[] = {50, 100, 250, 500, 1000};
    const bool fixed = core::is_fixed_v<T>;
    const auto as_t = [](double v) { return core::scalar_traits<T>::from_double(v); };
    for (int n = 0; n < shows; ++n) {
        std::ostringstream show;
        show.precision(17);
        // The first segment is steep and short: the axis leaves at once, at its limits.
        show << R"({"keyrig": 1, "channels": [{"name": "a", "type": "scalar", "keys": [)";
        show << R"({"t": 0, "v": 0, "interp": "linear"}, {"t": )" << r.uniform(0.05, 0.3) << R"(, "v": )"
             << (r.below(2) ? 80 : -80) << R"(, "interp": "linear"})";
        double t = 0.4;
        for (int k = 0; k < 2 + r.below(4); ++k) {
            show << R"(, {"t": )" << t << R"(, "v": )" << r.uniform(-90, 90) << R"(, "interp": "linear"})";
            t += r.uniform(0.05, 0.5);
        }
        show << "]}]}";
        const double vmax = r.below(2) ? r.uniform(50, 600) : 0;
        const double a = r.uniform(200, 5000);
        const int rate = rates[r.below(5)];
        std::ostringstream rig;
        rig.precision(17);
        rig << R"({"keyrig_rig": 1, "rate_hz": )" << rate
            << R"(, "devices": [{"name": "b", "type": "sim"}], "outputs": [{"channel": "a", "device": "b", "register": 1, "format": "f32", "limits": {"min": -100, "max": 100}, "max_acceleration": )"
            << a;
        if (vmax > 0) {
            rig << R"(, "max_speed": )" << vmax;
        }
        rig << "}]}";
        auto s = show::load_show_text(show.str(), "ahead.json");
        auto rg = rig::load_rig_text(rig.str(), "ahead.rig.json");
        ASSERT_TRUE(s.show && rg.rig) << show.str() << "\n" << rig.str();
        player::player_options o;
        o.fixed_point = fixed;
        player::triggers no_inputs;
        player::player p(*s.show, *rg.rig, {}, no_inputs, o, rate);
        enum class branch { hold, playing };
        std::vector<double> target, position;
        std::vector<branch> branches;
        for (std::int64_t k = 0; !p.finished() && k < 100'000; ++k) {
            const player::player_state before = p.state();
            p.tick(k, core::tick_time(k, rate));
            const player::player_state after = p.state();
            // The tick ran the state it began in — or homing, if it began the play.
            const player::player_state ran =
                before == player::player_state::idle && after != before ? player::player_state::homing : before;
            if (ran != player::player_state::homing && ran != player::player_state::playing &&
                ran != player::player_state::stopping) {
                continue;
            }
            branches.push_back(ran == player::player_state::playing ? branch::playing : branch::hold);
            target.push_back(p.detail(0).target);
            position.push_back(p.detail(0).position);
        }
        ASSERT_TRUE(p.finished());
        ASSERT_GT(target.size(), 10u);
        // Homing sampled the play's first look-ahead: no playing tick sampled it all at once.
        EXPECT_EQ(p.lookahead_primes(), 0u) << "show " << n;
        const double top = vmax > 0 ? std::min(vmax, a * player::max_lookahead_s) : a * player::default_lookahead_s;
        const std::size_t horizon = static_cast<std::size_t>(core::lookahead_ticks(top, a, rate));
        const T dt = as_t(1.0 / rate);
        core::motion_limiter<T> envelope({as_t(-100), as_t(100), as_t(top), as_t(a)}, as_t(target[0]));
        for (std::size_t k = 0; k < target.size(); ++k) {
            T lo = as_t(target[k]), hi = lo;
            if (branches[k] == branch::playing) {
                for (std::size_t j = k; j <= k + horizon; ++j) {
                    const T v = as_t(target[std::min(j, target.size() - 1)]);
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
            }
            const T x = envelope.step(as_t(target[k]), dt, lo, hi);
            ASSERT_EQ(core::scalar_traits<T>::to_double(x), position[k])
                << "show " << n << " tick " << k << " of " << target.size() << ", horizon " << horizon << "\n"
                << show.str() << "\n"
                << rig.str();
        }
    }
}

TEST(PlayerLookahead, TheAxisBrakesForTheNextNTicksTargetsInDouble) { lookahead_moves_as_defined<double>(31, 300); }
TEST(PlayerLookahead, TheAxisBrakesForTheNextNTicksTargetsInQ16) { lookahead_moves_as_defined<core::q16_16>(32, 300); }

// Issue 16's jaw: 0 → 30° in 0.3 s, held, with only max_acceleration 500: at most 30.05°.
TEST(SimLookahead, TheJawThatOvershotByHalfNowStopsAtTheShowsPeak) {
    auto s = show::load_show_text(R"({"keyrig": 1, "channels": [{"name": "jaw", "type": "scalar", "interp": "linear",
        "keys": [{"t": 0, "v": 0}, {"t": 0.3, "v": 30}, {"t": 0.35, "v": 30.05}, {"t": 1.5, "v": 0}]}]})",
                                  "jaw.json");
    auto rg = rig::load_rig_text(R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "b", "type": "sim"}],
        "outputs": [{"channel": "jaw", "device": "b", "register": 1, "format": "f32",
                     "limits": {"min": 0, "max": 90}, "max_acceleration": 500}]})",
                                 "jaw.rig.json");
    ASSERT_TRUE(s.show && rg.rig);
    for (const bool fixed : {false, true}) {
        sim::sim_options o;
        o.max_trace_points = 0;
        o.play.fixed_point = fixed;
        const sim::sim_result res = sim::run_sim(*s.show, *rg.rig, o);
        const auto& device = res.axes[0].device;
        const double peak = *std::max_element(device.begin(), device.end());
        EXPECT_LE(peak, 30.05 + (fixed ? 64.0 / 65536 : 1e-6)) << (fixed ? "Q16.16" : "double");
        EXPECT_GT(peak, 29.9) << "it does get there";
        EXPECT_EQ(res.axis_final[0].limits.forced_stop, 0u);
    }
}

} // namespace
