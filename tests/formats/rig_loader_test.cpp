// Rig files: the examples load (and match the example show), and each rule of a rig is
// enforced with a positioned message — alone, and against a show.
#include <gtest/gtest.h>

#include <cmath>

#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"

namespace {
using kr::rig::load_rig_file;
using kr::rig::load_rig_text;

const std::string examples = KR_EXAMPLES_DIR;

std::string rig_with(const std::string& devices, const std::string& outputs, const std::string& extra = "") {
    return R"({"keyrig_rig": 1, )" + extra + R"("devices": )" + devices + R"(, "outputs": )" + outputs + "}";
}
const std::string bus = R"([{"name": "bus", "type": "modbus-tcp", "host": "127.0.0.1", "port": 1502, "unit": 1},
                            {"name": "pins", "type": "gpiod", "chip": "gpiochip0"}])";

void expect_problem(const std::vector<kr::formats::diagnostic>& problems, const std::string& pointer,
                    const std::string& words) {
    std::string all;
    bool found = false;
    for (const auto& p : problems) {
        all += p.to_string() + "\n";
        found = found || (p.pointer == pointer && p.message.find(words) != std::string::npos);
    }
    EXPECT_TRUE(found) << "no problem at " << pointer << " saying \"" << words << "\"; got:\n" << all;
}

void expect_rig_problem(const std::string& text, const std::string& pointer, const std::string& words) {
    const auto r = load_rig_text(text, "r.json");
    EXPECT_FALSE(r.rig.has_value());
    expect_problem(r.problems, pointer, words);
}

std::vector<kr::formats::diagnostic> against_head_show(const std::string& rig_text) {
    const auto show = kr::show::load_show_file(examples + "/animatronic-head.json");
    EXPECT_TRUE(show.show.has_value());
    const auto rig = load_rig_text(rig_text, "r.json");
    EXPECT_TRUE(rig.rig.has_value()) << (rig.problems.empty() ? "" : rig.problems[0].to_string());
    if (!rig.rig || !show.show) {
        return {};
    }
    return kr::rig::check_rig_against_show(*rig.rig, *show.show, rig_text, "r.json");
}

TEST(RigFiles, ExamplesLoad) {
    for (const char* name :
         {"rigs/modbus-servo-board.json", "rigs/gpio-led-valve-board.json", "rigs/pan-tilt-head.json",
          "rigs/pca9685-head.rig.json", "animatronic-head.rig.json", "animatronic-head.bench.rig.json"}) {
        const auto r = load_rig_file(examples + "/" + name);
        EXPECT_TRUE(r.rig.has_value()) << name << ": " << (r.problems.empty() ? "" : r.problems[0].to_string());
    }
}

TEST(RigFiles, ExampleRigMatchesTheExampleShow) {
    const auto show = kr::show::load_show_file(examples + "/animatronic-head.json");
    const auto rig = load_rig_file(examples + "/animatronic-head.rig.json");
    ASSERT_TRUE(show.show && rig.rig);
    EXPECT_EQ(rig.rig->outputs.size(), 7u);
    EXPECT_EQ(rig.rig->rate_hz, 100);
}

TEST(RigFiles, CountsBeyondTheLimitsAreRefusedWhole) {
    std::string devices = "[";
    for (std::size_t d = 0; d <= kr::rig::max_devices; ++d) {
        devices += (d ? ", " : "") + std::string(R"({"name": "d)") + std::to_string(d) + R"(", "type": "sim"})";
    }
    expect_rig_problem(rig_with(devices + "]", "[]"), "/devices", "at most 64 devices, found 65");
    std::string outputs = "[";
    for (std::size_t o = 0; o <= kr::rig::max_outputs; ++o) {
        outputs += (o ? ", " : "") + std::string(R"({"channel": "c", "device": "pins", "line": 1})");
    }
    expect_rig_problem(rig_with(bus, outputs + "]"), "/outputs", "at most 1024 outputs, found 1025");
    std::string faults = "[";
    for (std::size_t f = 0; f <= kr::rig::max_sim_faults; ++f) {
        faults += (f ? ", " : "") + std::string(R"({"from": 1, "to": 2, "kind": "timeout"})");
    }
    expect_rig_problem(rig_with(R"([{"name": "b", "type": "modbus-tcp", "host": "127.0.0.1", "sim": {"faults": )" +
                                    faults + "]}}]",
                                "[]"),
                       "/devices/0/sim/faults", "at most 1024 faults, found 1025");
}

TEST(RigFiles, MapIsLinearFromChannelToDeviceUnits) {
    const kr::rig::linear_map m{0, 45, 1000, 2000};
    EXPECT_DOUBLE_EQ(m.apply(0), 1000);
    EXPECT_DOUBLE_EQ(m.apply(45), 2000);
    EXPECT_DOUBLE_EQ(m.apply(22.5), 1500);
}

TEST(RigFiles, UnknownDeviceSuggestsTheNearest) {
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "buss", "register": 1}])"), "/outputs/0/device",
                       "unknown device \"buss\" (did you mean \"bus\"?)");
}

TEST(RigFiles, UnknownChannel) {
    expect_problem(against_head_show(rig_with(bus, R"([{"channel": "jaws", "device": "bus", "register": 1}])")),
                   "/outputs/0/channel", "the show has no channel \"jaws\" (did you mean \"jaw\"?)");
}

TEST(RigFiles, TypeMismatchQuatOnAPlainServo) {
    expect_problem(against_head_show(rig_with(bus, R"([{"channel": "neck", "device": "bus", "register": 1}])")),
                   "/outputs/0/channel", "needs a scalar channel; \"neck\" is quat");
    expect_problem(against_head_show(rig_with(bus, R"([{"channel": "jaw", "device": "bus",
        "pan": {"register": 1}, "tilt": {"register": 2}}])")),
                   "/outputs/0/channel", "a pan-tilt output needs a quat channel");
    expect_problem(against_head_show(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "registers": [1, 2, 3]}])")),
                   "/outputs/0/channel", "an RGB output needs a vec3 channel");
}

TEST(RigFiles, OutputOnTheWrongKindOfDevice) {
    expect_rig_problem(rig_with(bus, R"([{"channel": "smile", "device": "bus", "line": 4}])"), "/outputs/0/device",
                       "needs a gpiod (or sim) device");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "pins", "register": 4}])"), "/outputs/0/device",
                       "need a Modbus (or sim) device");
}

TEST(RigFiles, AddressOutOfRange) {
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 70000}])"),
                       "/outputs/0/register", "out of range [0, 65535]");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 65535, "format": "f32"}])"),
                       "/outputs/0/register", "run past the last register");
    expect_rig_problem(rig_with(bus, R"([{"channel": "smile", "device": "pins", "line": 5000}])"), "/outputs/0/line",
                       "out of range");
}

TEST(RigFiles, OverlappingRegisters) {
    // A 32-bit value at 10 takes 10 and 11.
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 10, "format": "u32"},
                                         {"channel": "brow", "device": "bus", "register": 11}])"),
                       "/outputs/1/register", "overlap those of /outputs/0/register");
    // The same address on another unit is fine.
    const auto ok = load_rig_text(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 10},
                                                   {"channel": "brow", "device": "bus", "register": 10, "unit": 2}])"),
                                  "r.json");
    EXPECT_TRUE(ok.rig.has_value());
}

TEST(RigFiles, ALineOrCoilUsedTwice) {
    expect_rig_problem(rig_with(bus, R"([{"channel": "smile", "device": "pins", "line": 4},
                                         {"channel": "jaw", "device": "pins", "line": 4}])"),
                       "/outputs/1/line", "line 4 of \"pins\" is already driven by /outputs/0");
    expect_rig_problem(rig_with(bus, R"([{"channel": "smile", "device": "bus", "coil": 4},
                                         {"channel": "jaw", "device": "bus", "coil": 4}])"),
                       "/outputs/1/coil", "coil 4 of \"bus\" is already driven");
}

TEST(RigFiles, MapWithEqualInEnds) {
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1,
                                          "map": {"in": [10, 10], "out": [1000, 2000]}}])"),
                       "/outputs/0/map/in", "the two \"in\" ends are equal");
    // Found by fuzz_register_mapping: ends a denormal apart made the slope infinite (every
    // word sent was the format's extreme).
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1,
                                          "map": {"in": [2.7922281614910613e-309, 0], "out": [0, 2000]}}])"),
                       "/outputs/0/map/in", "they must be at least 1e-06 apart");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1,
                                          "map": {"in": [5, 5.0000005], "out": [0, 2000]}}])"),
                       "/outputs/0/map/in", "the two \"in\" ends are 4.999999996e-07 apart");
}

TEST(RigFiles, RateOutOfRange) {
    expect_rig_problem(rig_with(bus, "[]", R"("rate_hz": 0, )"), "/rate_hz", "out of range [1, 1000]");
    expect_rig_problem(rig_with(bus, "[]", R"("rate_hz": 5000, )"), "/rate_hz", "out of range [1, 1000]");
    expect_rig_problem(rig_with(bus, "[]", R"("rate_hz": 99.5, )"), "/rate_hz", "whole number");
}

TEST(RigFiles, DevicesAreChecked) {
    expect_rig_problem(
        rig_with(R"([{"name": "a", "type": "modbus-rtu", "port": "/dev/ttyUSB0", "baud": 115201}])", "[]"),
        "/devices/0/baud", "not a standard rate");
    expect_rig_problem(
        rig_with(R"([{"name": "a", "type": "modbus-rtu", "port": "/dev/ttyUSB0", "frame_gap_us": -1}])", "[]"),
        "/devices/0/frame_gap_us", "out of range");
    expect_rig_problem(rig_with(R"([{"name": "a", "type": "modbus-tcp", "host": "h", "port": 0}])", "[]"),
                       "/devices/0/port", "out of range");
    expect_rig_problem(rig_with(R"([{"name": "a", "type": "sim"}, {"name": "a", "type": "sim"}])", "[]"),
                       "/devices/1/name", "duplicate device name");
    expect_rig_problem(rig_with(R"([{"name": "a", "type": "canbus"}])", "[]"), "/devices/0/type",
                       "unknown device type");
    expect_rig_problem(rig_with(R"([{"name": "a", "type": "gpiod", "chip": "gpiochip0", "chipp": 1}])", "[]"),
                       "/devices/0/chipp", "unknown field \"chipp\" (did you mean \"chip\"?)");
}

TEST(RigFiles, LimitsAndAxes) {
    expect_rig_problem(
        rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1, "limits": {"min": 5, "max": 1}}])"),
        "/outputs/0/limits", "is above \"max\"");
    expect_rig_problem(rig_with(bus, R"([{"channel": "neck", "device": "bus", "axes": {"pan": "Z", "tilt": "Z"},
                                          "pan": {"register": 1}, "tilt": {"register": 2}}])"),
                       "/outputs/0/axes", "different axes");
}

TEST(RigFiles, SafetyFieldsAreRead) {
    const auto r = load_rig_file(examples + "/animatronic-head.rig.json");
    ASSERT_TRUE(r.rig);
    const auto& jaw = r.rig->outputs[0];
    EXPECT_EQ(jaw.target.max_speed, 120);
    EXPECT_EQ(jaw.target.max_acceleration, 2000);
    EXPECT_TRUE(jaw.target.has_safe);
    EXPECT_EQ(jaw.estop, kr::rig::estop_action::safe);
    EXPECT_EQ(r.rig->outputs[2].estop, kr::rig::estop_action::off);
    EXPECT_EQ(r.rig->outputs[3].pan.max_speed, 90);
    EXPECT_EQ(r.rig->devices[2].on_fault, kr::rig::fault_policy::continue_others);
    EXPECT_EQ(r.rig->devices[0].fault_after_ms, 500);
    EXPECT_TRUE(r.rig->inputs.estop.present);
    EXPECT_FALSE(r.rig->inputs.estop.active_high);
    EXPECT_EQ(r.rig->inputs.start.line, 5);
}

TEST(RigFiles, SafetyFieldsAreChecked) {
    expect_rig_problem(
        rig_with(
            bus,
            R"([{"channel": "jaw", "device": "bus", "register": 1, "limits": {"min": 0, "max": 40}, "safe": 50}])"),
        "/outputs/0/safe", "outside the limits");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1, "estop": "safe"}])"),
                       "/outputs/0/estop", "needs a safe pose");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1, "estop": "stop"}])"),
                       "/outputs/0/estop", "unknown e-stop action \"stop\"");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1, "max_speed": -3}])"),
                       "/outputs/0/max_speed", "out of range");
    expect_rig_problem(
        rig_with(
            bus,
            R"([{"channel": "neck", "device": "bus", "pan": {"register": 1, "safe": 0}, "tilt": {"register": 2}}])"),
        "/outputs/0", "for both pan and tilt");
    expect_rig_problem(rig_with(bus, R"([{"channel": "smile", "device": "pins", "line": 3, "safe": 1}])"),
                       "/outputs/0/safe", "true (on) or false");
    expect_rig_problem(rig_with(R"([{"name": "bus", "type": "modbus-tcp", "host": "h", "on_fault": "ignore"}])", "[]"),
                       "/devices/0/on_fault", "unknown fault policy");
}

TEST(RigFiles, InputsAreChecked) {
    const std::string outputs = R"([{"channel": "smile", "device": "pins", "line": 3}])";
    expect_rig_problem(rig_with(bus, outputs, R"("inputs": {"start": {"device": "bus", "line": 1}}, )"),
                       "/inputs/start/device", "must be a gpiod");
    expect_rig_problem(rig_with(bus, outputs, R"("inputs": {"start": {"device": "pins", "line": 3}}, )"),
                       "/inputs/start/line", "is an output");
    expect_rig_problem(
        rig_with(bus, outputs,
                 R"("inputs": {"start": {"device": "pins", "line": 4}, "stop": {"device": "pins", "line": 4}}, )"),
        "/inputs/stop/line", "already the input /inputs/start");
    expect_rig_problem(
        rig_with(bus, outputs, R"("inputs": {"estop": {"device": "pins", "line": 4, "active": "lo"}}, )"),
        "/inputs/estop/active", "\"high\" or \"low\"");
    expect_rig_problem(rig_with(bus, outputs, R"("inputs": {"go": {"device": "pins", "line": 4}}, )"), "/inputs/go",
                       "unknown field");
    expect_rig_problem(rig_with(bus, outputs, R"("inputs": {"start": {"device": "nowhere", "line": 4}}, )"),
                       "/inputs/start/device", "unknown device");
}

TEST(RigFiles, VersionIsRequired) {
    expect_rig_problem(R"({"devices": [], "outputs": []})", "", "missing \"keyrig_rig\"");
}

} // namespace

namespace {

// Trim and map stay inside the limits (issue 16): the limits bound what is sent, trim included.
TEST(RigFiles, ATrimAsLargeAsTheLimitsIsRefused) {
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1,
        "limits": {"min": 0, "max": 90}, "trim": 1e6}])"),
                       "/outputs/0/trim", "is as large as the range of \"limits\"");
    expect_rig_problem(rig_with(bus, R"([{"channel": "neck", "device": "bus", "axes": {"pan": "Z", "tilt": "Y"},
        "pan": {"register": 1, "limits": {"min": -80, "max": 80}, "trim": -160},
        "tilt": {"register": 2}}])"),
                       "/outputs/0/pan/trim", "no trimmed value could stay within them");
    // A trim smaller than the range loads.
    EXPECT_TRUE(load_rig_text(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1,
        "limits": {"min": 0, "max": 90}, "trim": 5}])"),
                              "r.json")
                    .rig.has_value());
}

TEST(RigFiles, LimitsWhoseMapLeavesTheRegisterFormatAreRefused) {
    // 0…90 ↦ 1000…2000 per 45: 90 ↦ 3000 fits u16, but 0…90 over in [0, 1] out [0, 1000] gives 90000.
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1,
        "limits": {"min": 0, "max": 90}, "map": {"in": [0, 1], "out": [0, 1000]}}])"),
                       "/outputs/0/map", "beyond what the register format holds (0 … 65535)");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1, "format": "s16",
        "limits": {"min": -10, "max": 10}, "map": {"in": [0, 1], "out": [0, 5000]}}])"),
                       "/outputs/0/map", "(-32768 … 32767)");
    // Unsigned formats cannot take a negative device value either.
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1,
        "limits": {"min": -10, "max": 10}}])"),
                       "/outputs/0/map", "map to -10 … 10");
    // Within the format, and f32 (any value), load.
    EXPECT_TRUE(load_rig_text(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1, "format": "f32",
        "limits": {"min": -1e6, "max": 1e6}}])"),
                              "r.json")
                    .rig.has_value());
}

} // namespace

namespace {
TEST(RigFiles, AudioLatencyIsMillisecondsWithinTwoSeconds) {
    const std::string outputs = R"([{"channel": "jaw", "device": "bus", "register": 1}])";
    const auto r = load_rig_text(rig_with(bus, outputs, R"("audio_latency_ms": 42.5, )"), "r.json");
    ASSERT_TRUE(r.rig.has_value());
    EXPECT_DOUBLE_EQ(r.rig->audio_latency_ms, 42.5);
    EXPECT_DOUBLE_EQ(load_rig_text(rig_with(bus, outputs), "r.json").rig->audio_latency_ms, 0);
    expect_rig_problem(rig_with(bus, outputs, R"("audio_latency_ms": 2500, )"), "/audio_latency_ms",
                       "\"audio_latency_ms\" 2500 is out of range [0, 2000]");
    expect_rig_problem(rig_with(bus, outputs, R"("audio_latency_ms": "40 ms", )"), "/audio_latency_ms",
                       "must be a number");
}
} // namespace

namespace {
const std::string head_board = R"([{"name": "head", "type": "modbus-tcp", "host": "127.0.0.1", "port": 1502}])";
std::string live_neck(const std::string& more) {
    return R"([{"channel": "neck", "device": "head", "axes": {"pan": "Z", "tilt": "Y"}, )" + more +
           R"("pan": {"register": 100, "map": {"in": [-90, 90], "out": [500, 2500]}},
              "tilt": {"register": 101, "map": {"in": [-45, 45], "out": [1000, 2000]}}}])";
}
} // namespace

TEST(RigFiles, ALivePanTiltHasItsMountBlendAndTimeToLive) {
    const auto r = load_rig_text(rig_with(head_board, live_neck(R"("live": true, "blend_ms": 250, "ttl_ms": 900,
        "mount": {"position": [1, 2, 1.5], "euler": {"order": "ZYX", "deg": [90, 0, 0]}}, )")),
                                 "r.json");
    ASSERT_TRUE(r.rig) << r.problems[0].to_string();
    const auto& o = r.rig->outputs[0];
    EXPECT_TRUE(o.live);
    EXPECT_DOUBLE_EQ(o.blend_ms, 250);
    EXPECT_DOUBLE_EQ(o.ttl_ms, 900);
    EXPECT_DOUBLE_EQ(o.mount_position[1], 2);
    // A quarter turn about Z: (cos 45°, 0, 0, sin 45°).
    EXPECT_NEAR(o.mount_rotation[0], std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(o.mount_rotation[3], std::sqrt(0.5), 1e-12);
    const auto defaults = load_rig_text(rig_with(head_board, live_neck(R"("live": true, )")), "r.json");
    ASSERT_TRUE(defaults.rig);
    EXPECT_DOUBLE_EQ(defaults.rig->outputs[0].blend_ms, 300);
    EXPECT_DOUBLE_EQ(defaults.rig->outputs[0].ttl_ms, 2000);
    EXPECT_DOUBLE_EQ(defaults.rig->outputs[0].mount_rotation[0], 1);
}

TEST(RigFiles, LiveMembersAreChecked) {
    expect_rig_problem(rig_with(head_board, live_neck(R"("live": "yes", )")), "/outputs/0/live", "true or false");
    expect_rig_problem(rig_with(head_board, live_neck(R"("mount": {"position": [0, 0, 1]}, )")), "/outputs/0/mount",
                       "for a live output");
    expect_rig_problem(rig_with(head_board, live_neck(R"("live": true, "ttl_ms": 5, )")), "/outputs/0/ttl_ms",
                       "ttl_ms");
    expect_rig_problem(rig_with(head_board, live_neck(R"("live": true, "mount": {"euler": {"order": "ZZX",
        "deg": [0, 0, 0]}}, )")),
                       "/outputs/0/mount/euler/order", "Euler order");
    expect_rig_problem(rig_with(head_board, live_neck(R"("live": true, "mount": {"position": [0, 0]}, )")),
                       "/outputs/0/mount/position", "[x, y, z]");
    expect_rig_problem(rig_with(head_board, live_neck(R"("live": true, "mount": {"place": [0, 0, 0]}, )")),
                       "/outputs/0/mount/place", "");
    expect_rig_problem(rig_with(bus, R"([{"channel": "jaw", "device": "bus", "register": 1, "live": true}])"),
                       "/outputs/0/live", "");
}

namespace {
const std::string pca = R"([{"name": "servos", "type": "pca9685", "bus": "/dev/i2c-1", "address": 64, "pwm_hz": 50}])";
const std::string servo0 =
    R"({"channel": "jaw", "device": "servos", "pwm": 0, "map": {"in": [0, 180], "out": [500, 2500]}})";

TEST(RigFiles, APca9685BoardTakesServosLedsAndPanTilts) {
    const auto r = load_rig_text(
        rig_with(
            R"([{"name": "servos", "type": "pca9685", "bus": "/dev/i2c-1", "address": "0x41", "pwm_hz": 60,
                      "oscillator_hz": 26000000}])",
            R"([{"channel": "jaw", "device": "servos", "channel_index": 0, "map": {"in": [0, 180], "out": [500, 2500]},
                      "estop": "off"},
                     {"channel": "glow", "device": "servos", "pwm": 1, "duty": true, "gamma": 2.2},
                     {"channel": "eyes", "device": "servos", "pwms": [2, 3, 4]},
                     {"channel": "neck", "device": "servos", "axes": {"pan": "Y", "tilt": "X"},
                      "pan": {"pwm": 5, "map": {"in": [-90, 90], "out": [500, 2500]}},
                      "tilt": {"pwm": 6, "map": {"in": [-45, 45], "out": [1000, 2000]}}}])"),
        "r.json");
    ASSERT_TRUE(r.rig.has_value()) << r.problems[0].to_string();
    const kr::rig::device_model& d = r.rig->devices[0];
    EXPECT_EQ(d.type, kr::rig::device_type::pca9685);
    EXPECT_EQ(d.i2c_bus, "/dev/i2c-1");
    EXPECT_EQ(d.i2c_address, 0x41);
    // The data sheet's PRE_SCALE = round(osc / (4096 × f)) − 1: 26e6 / (4096 × 60) = 105.79 → 105.
    EXPECT_EQ(d.prescale, 105);
    const auto& o = r.rig->outputs;
    EXPECT_EQ(o[0].target.pwm, kr::rig::pwm_signal::pulse_us);
    EXPECT_EQ(o[0].target.address, 0);
    EXPECT_EQ(o[0].estop, kr::rig::estop_action::off);
    EXPECT_EQ(o[0].target.off_word, 0) << "e-stop off: the word 0, the chip's full-off bit";
    EXPECT_EQ(o[1].target.pwm, kr::rig::pwm_signal::duty);
    EXPECT_DOUBLE_EQ(o[1].target.map.apply(1.0), 4095) << "a duty of 1 is 4095 counts";
    EXPECT_DOUBLE_EQ(o[1].gamma, 2.2);
    EXPECT_EQ(o[2].kind, kr::rig::output_kind::rgb);
    EXPECT_EQ(o[2].rgb[2].address, 4);
    EXPECT_EQ(o[2].rgb[2].pwm, kr::rig::pwm_signal::duty);
    EXPECT_EQ(o[3].tilt.address, 6);
    EXPECT_EQ(o[3].tilt.pwm, kr::rig::pwm_signal::pulse_us);
    EXPECT_EQ(o[3].pan_axis, 'Y');
    EXPECT_EQ(o[3].tilt_axis, 'X');
}

TEST(RigFiles, Pca9685RulesAreChecked) {
    auto with_device = [](const std::string& device_members) {
        return rig_with(R"([{"name": "servos", "type": "pca9685", "bus": "/dev/i2c-1", )" + device_members + "}]",
                        "[" + servo0 + "]");
    };
    expect_rig_problem(with_device(R"("address": 112)"), "/devices/0/address", "All Call");
    EXPECT_TRUE(load_rig_text(with_device(R"("address": 112, "all_call": true)"), "r.json").rig.has_value())
        << "0x70 when asked for";
    expect_rig_problem(with_device(R"("address": 32)"), "/devices/0/address", "0x40 … 0x7f");
    expect_rig_problem(with_device(R"("address": 128)"), "/devices/0/address", "\"address\"");
    expect_rig_problem(with_device(R"("address": "0x4g")"), "/devices/0/address", "7-bit I2C address");
    expect_rig_problem(with_device(R"("pwm_hz": 20)"), "/devices/0/pwm_hz", "\"pwm_hz\"");
    expect_rig_problem(with_device(R"("pwm_hz": 1600)"), "/devices/0/pwm_hz", "\"pwm_hz\"");
    expect_rig_problem(with_device(R"("pwm_hz": 1526, "oscillator_hz": 20000000)"), "/devices/0/pwm_hz",
                       "PRE_SCALE outside the chip's 3 … 255");
    expect_rig_problem(rig_with(R"([{"name": "servos", "type": "pca9685"}])", "[" + servo0 + "]"), "/devices/0",
                       "missing \"bus\"");
    expect_rig_problem(rig_with(pca, "[" + servo0 + "," + servo0 + "]"), "/outputs/1/pwm",
                       "PWM channel 0 of \"servos\" is already driven by /outputs/0/pwm");
    expect_rig_problem(
        rig_with(pca,
                 R"([{"channel": "jaw", "device": "servos", "pwm": 16, "map": {"in": [0, 1], "out": [1000, 2000]}}])"),
        "/outputs/0/pwm", "0 … 15");
    // At 50 Hz the period is 4096 × 122 / 25 MHz = 19988 µs: a 20000 µs pulse does not fit.
    expect_rig_problem(
        rig_with(pca,
                 R"([{"channel": "jaw", "device": "servos", "pwm": 0, "map": {"in": [0, 1], "out": [1000, 20000]}}])"),
        "/outputs/0/map", "period of 19988");
    expect_rig_problem(
        rig_with(pca, R"([{"channel": "jaw", "device": "servos", "pwm": 0, "map": {"in": [0, 1], "out": [0, 2000]}}])"),
        "/outputs/0/map", "above 0");
    EXPECT_TRUE(load_rig_text(
                    rig_with(pca, R"([{"channel": "jaw", "device": "servos", "pwm": 0, "limits": {"min": 0.1, "max": 1},
                                                  "map": {"in": [0, 1], "out": [0, 2000]}}])"),
                    "r.json")
                    .rig.has_value())
        << "the limits keep the pulse above 0";
    expect_rig_problem(rig_with(pca, R"([{"channel": "jaw", "device": "servos", "pwm": 0}])"), "/outputs/0",
                       "needs \"map\"");
    expect_rig_problem(
        rig_with(
            pca,
            R"([{"channel": "jaw", "device": "servos", "pwm": 0, "duty": true, "map": {"in": [0, 1], "out": [0, 2]}}])"),
        "/outputs/0/map", "duty is 0 … 1");
    expect_rig_problem(rig_with(pca, R"([{"channel": "jaw", "device": "servos", "register": 0}])"), "/outputs/0",
                       "needs \"pwm\"");
    expect_rig_problem(
        rig_with(
            pca,
            R"([{"channel": "jaw", "device": "servos", "pwm": 0, "off": 0, "map": {"in": [0, 1], "out": [1000, 2000]}}])"),
        "/outputs/0/off", "");
    expect_rig_problem(
        rig_with(
            pca,
            R"([{"channel": "jaw", "device": "servos", "pwm": 0, "gamma": 2, "map": {"in": [0, 1], "out": [1000, 2000]}}])"),
        "/outputs/0/gamma", "for an LED");
}
} // namespace
