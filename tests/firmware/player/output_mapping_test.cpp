// What each kind of output sends for a channel value, as docs/rig-format.md defines it. The
// expected device values are worked from the definitions by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kr/core/geometry/euler.hpp"
#include "kr/firmware/player/output_mapping.hpp"
#include "kr/formats/rig/rig_loader.hpp"

namespace {
using namespace kr::rig;
using namespace kr::player;

register_target servo() {
    register_target t;
    t.map = {0, 45, 1000, 2000};
    t.limits = {true, 0, 40};
    return t;
}

TEST(OutputMapping, LinearMapRoundedToNearest) {
    const auto r = map_register(servo(), 22.5);
    EXPECT_DOUBLE_EQ(r.device_value, 1500);
    EXPECT_EQ(r.words.word[0], 1500);
    EXPECT_FALSE(r.limited);
    EXPECT_EQ(map_register(servo(), 10).words.word[0], 1222); // 1000 + 10·1000/45 = 1222.2
}

TEST(OutputMapping, LimitsClampInChannelUnitsBeforeTheMap) {
    const auto r = map_register(servo(), 44); // beyond max 40
    EXPECT_TRUE(r.limited);
    EXPECT_EQ(r.words.word[0], 1889); // 1000 + 40·1000/45 = 1888.9
    EXPECT_EQ(map_register(servo(), -5).words.word[0], 1000);
}

TEST(OutputMapping, TrimAndReverse) {
    register_target t = servo();
    t.reverse = true;
    EXPECT_EQ(map_register(t, 0).words.word[0], 2000); // mirrored within [0, 45]
    EXPECT_EQ(map_register(t, 45 - 40).words.word[0], 1889);
    t.reverse = false;
    t.trim = 4.5;
    EXPECT_EQ(map_register(t, 0).words.word[0], 1100);
}

TEST(OutputMapping, RgbGamma) {
    output_model o;
    o.kind = output_kind::rgb;
    for (auto& c : o.rgb) {
        c.map = {0, 1, 0, 65535};
    }
    o.gamma = 2.2;
    const auto r = map_rgb(o, {0.5, 1.0, -0.2});
    EXPECT_EQ(r[0].words.word[0], static_cast<std::uint16_t>(std::lround(std::pow(0.5, 2.2) * 65535)));
    EXPECT_EQ(r[1].words.word[0], 65535);
    EXPECT_EQ(r[2].words.word[0], 0); // clamped to 0 before gamma
}

TEST(OutputMapping, DigitalHysteresis) {
    output_model o;
    o.threshold = 0.5;
    o.hysteresis = 0.2; // on at ≥ 0.6, off below 0.4
    digital_output_state s(o);
    EXPECT_FALSE(s.update(0.55, 0));
    EXPECT_TRUE(s.update(0.6, 10'000));
    EXPECT_TRUE(s.update(0.45, 20'000)); // inside the band: stays on
    EXPECT_FALSE(s.update(0.39, 30'000));
}

TEST(OutputMapping, DigitalMinimumOnAndOffTimes) {
    output_model o;
    o.min_on_ms = 80;
    o.min_off_ms = 120;
    digital_output_state s(o);
    EXPECT_TRUE(s.update(1, 0));
    EXPECT_TRUE(s.update(0, 50'000));   // on for 50 ms < 80: stays on
    EXPECT_FALSE(s.update(0, 80'000));  // 80 ms reached
    EXPECT_FALSE(s.update(1, 150'000)); // off for 70 ms < 120
    EXPECT_TRUE(s.update(1, 200'000));  // 120 ms reached
}

TEST(OutputMapping, PanTiltFromTheExampleRig) {
    const auto rig = load_rig_file(std::string(KR_EXAMPLES_DIR) + "/rigs/pan-tilt-head.json");
    ASSERT_TRUE(rig.rig);
    const output_model& head = rig.rig->outputs[0];
    const double d = std::numbers::pi / 180; // the test's own conversion, not the mapper's
    auto head_at = [&](double yaw, double pitch, double roll) {
        return kr::core::from_euler(kr::core::euler_order::zyx, kr::core::vec3<double>{yaw * d, pitch * d, roll * d});
    };
    // Yaw 30°, pitch 10°, with a roll the head cannot do: pan 30, tilt 10.
    auto r = pan_tilt_targets(head, head_at(30, 10, 25), 0);
    EXPECT_NEAR(r.pan, 30, 1e-9);
    EXPECT_NEAR(r.tilt, 10, 1e-9);
    EXPECT_EQ(map_register(head.pan, r.pan).words.word[0], 1833);   // 500 + (30 + 90)·2000/180 = 1833.3
    EXPECT_EQ(map_register(head.tilt, r.tilt).words.word[0], 1611); // 1000 + (10 + 45)·1000/90 = 1611.1
    // Turning on through 180°: the pan continues relative to where the pan axis is (then the
    // limits at ±80° hold it).
    r = pan_tilt_targets(head, head_at(170, 0, 0), 30);
    EXPECT_NEAR(r.pan, 170, 1e-9);
    r = pan_tilt_targets(head, head_at(-170, 0, 0), r.pan);
    EXPECT_NEAR(r.pan, 190, 1e-9); // not −170: never the long way round
    const mapped_register pan = map_register(head.pan, r.pan);
    EXPECT_TRUE(pan.limited);
    EXPECT_EQ(pan.words.word[0], 2389); // clamped at 80°: 500 + 170·2000/180 = 2388.9
    // The same orientation from a pan axis that stands at −100°: −170 is the short way.
    EXPECT_NEAR(pan_tilt_targets(head, head_at(-170, 0, 0), -100).pan, -170, 1e-9);
}

} // namespace
