// What each kind of output sends for a channel value, as docs/rig-format.md defines it, through
// the tables the player runs on (rig_tables_builder), in double and in the Q16.16 of the
// bare-metal image. The expected device values are worked from the definitions by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kr/core/geometry/euler.hpp"
#include "kr/firmware/player/output_mapping.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/formats/rig/rig_loader.hpp"

namespace {
using namespace kr::rig;
using namespace kr::player;

using kr::core::q16_16;

register_target servo() {
    register_target t;
    t.map = {0, 45, 1000, 2000};
    t.limits = {true, 0, 40};
    return t;
}

mapped_register<double> map_register(const register_target& t, double v) {
    return kr::player::map_register(axis_entry_from<double>(t), v);
}
mapped_register<q16_16> map_fixed(const register_target& t, double v) {
    return kr::player::map_register(axis_entry_from<q16_16>(t), q16_16::from_double(v));
}

TEST(OutputMapping, LinearMapRoundedToNearest) {
    const auto r = map_register(servo(), 22.5);
    EXPECT_DOUBLE_EQ(r.device_value, 1500);
    EXPECT_EQ(r.words.word[0], 1500);
    EXPECT_FALSE(r.limited);
    EXPECT_EQ(map_register(servo(), 10).words.word[0], 1222); // 1000 + 10·1000/45 = 1222.2
}

TEST(OutputMapping, TrimComesBeforeTheLimits) {
    register_target t = servo(); // limits 0…40
    t.trim = 4.5;
    EXPECT_EQ(map_register(t, 40).words.word[0], 1889) << "40 + 4.5 is held to 40: 1000 + 40·1000/45";
    EXPECT_TRUE(map_register(t, 40).limited);
    EXPECT_EQ(map_register(t, 30).words.word[0], 1767) << "30 + 4.5 = 34.5: 1766.7";
    // The envelope keeps the untrimmed value within the limits less the trim.
    const axis_entry<double> a = axis_entry_from<double>(t);
    EXPECT_DOUBLE_EQ(a.limits.min, -4.5);
    EXPECT_DOUBLE_EQ(a.limits.max, 35.5);
}

TEST(OutputMapping, FixedPointGivesTheSameWords) {
    // Q16.16 channel values, 64-bit device values, a Q32.32 slope: the same rounded words.
    EXPECT_EQ(map_fixed(servo(), 22.5).words.word[0], 1500);
    EXPECT_EQ(map_fixed(servo(), 10).words.word[0], 1222);
    EXPECT_EQ(map_fixed(servo(), 44).words.word[0], 1889);
    EXPECT_TRUE(map_fixed(servo(), 44).limited);
    register_target wide; // 0…1 ↦ 0…65535: far beyond what Q16.16 holds
    wide.map = {0, 1, 0, 65535};
    EXPECT_EQ(map_fixed(wide, 1).words.word[0], 65535);
    EXPECT_EQ(map_fixed(wide, 0.5).words.word[0], 32768); // 32767.5 rounds away from zero
    register_target s32;                                  // −1…1 ↦ −2·10⁹…2·10⁹ in an s32 pair
    s32.map = {-1, 1, -2e9, 2e9};
    s32.format = kr::hal::modbus::register_format::s32;
    const auto w = map_fixed(s32, -0.25).words; // −5·10⁸ = 0xE2329B00
    EXPECT_EQ(w.count, 2);
    EXPECT_EQ(w.word[0], 0xE232);
    EXPECT_EQ(w.word[1], 0x9B00);
    register_target reversed = servo(); // in0 + in1 − v done in 64 bits
    reversed.reverse = true;
    reversed.map = {20000, 30000, 0, 1000};
    reversed.limits = {};
    EXPECT_EQ(map_fixed(reversed, 20000).words.word[0], 1000);
    EXPECT_EQ(map_fixed(reversed, 29000).words.word[0], 100);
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
    const output_entry<double> e = output_entry_from<double>(o);
    const axis_entry<double> c = axis_entry_from<double>(o.rgb[0], true);
    EXPECT_EQ(map_rgb_component(e, c, 0.5).words.word[0],
              static_cast<std::uint16_t>(std::lround(std::pow(0.5, 2.2) * 65535)));
    EXPECT_EQ(map_rgb_component(e, c, 1.0).words.word[0], 65535);
    EXPECT_EQ(map_rgb_component(e, c, -0.2).words.word[0], 0); // clamped to 0 before gamma
}

TEST(OutputMapping, RgbGammaInFixedPointFromItsTable) {
    output_model o;
    o.kind = output_kind::rgb;
    o.gamma = 2.2;
    const std::vector<std::int32_t> table = fixed_gamma_table(o.gamma);
    output_entry<q16_16> e = output_entry_from<q16_16>(o);
    e.gamma_table = table.data();
    // Within a few Q16.16 steps of std::pow over the whole range (linear between 257 entries:
    // the error bound h²/8·max|f''| = 2.64/(8·256²) ≈ 5·10⁻⁶, about 0.33 of a step).
    double worst = 0;
    for (int i = 0; i <= 4096; ++i) {
        const double c = i / 4096.0;
        const double got = led_level(e, q16_16::from_double(c)).to_double();
        worst = std::max(worst, std::fabs(got - std::pow(q16_16::from_double(c).to_double(), 2.2)));
    }
    EXPECT_LT(worst, 2.0 / 65536);
    EXPECT_EQ(led_level(e, q16_16::from_double(1.5)).raw(), 65536); // clamped to 1
    EXPECT_EQ(led_level(e, q16_16::from_double(-0.5)).raw(), 0);
}

TEST(OutputMapping, DigitalHysteresis) {
    output_model o;
    o.threshold = 0.5;
    o.hysteresis = 0.2; // on at ≥ 0.6, off below 0.4
    digital_output_state<double> s(output_entry_from<double>(o));
    EXPECT_FALSE(s.update(0.55, 0));
    EXPECT_TRUE(s.update(0.6, 10'000));
    EXPECT_TRUE(s.update(0.45, 20'000)); // inside the band: stays on
    EXPECT_FALSE(s.update(0.39, 30'000));
}

TEST(OutputMapping, DigitalMinimumOnAndOffTimes) {
    output_model o;
    o.min_on_ms = 80;
    o.min_off_ms = 120;
    digital_output_state<double> s(output_entry_from<double>(o));
    EXPECT_TRUE(s.update(1, 0));
    EXPECT_TRUE(s.update(0, 50'000));   // on for 50 ms < 80: stays on
    EXPECT_FALSE(s.update(0, 80'000));  // 80 ms reached
    EXPECT_FALSE(s.update(1, 150'000)); // off for 70 ms < 120
    EXPECT_TRUE(s.update(1, 200'000));  // 120 ms reached
}

TEST(OutputMapping, PanTiltFromTheExampleRig) {
    const auto rig = load_rig_file(std::string(KR_EXAMPLES_DIR) + "/rigs/pan-tilt-head.json");
    ASSERT_TRUE(rig.rig);
    const output_model& model = rig.rig->outputs[0];
    const output_entry<double> head = output_entry_from<double>(model);
    const double d = std::numbers::pi / 180; // the test's own conversion, not the mapper's
    auto head_at = [&](double yaw, double pitch, double roll) {
        return kr::core::from_euler(kr::core::euler_order::zyx, kr::core::vec3<double>{yaw * d, pitch * d, roll * d});
    };
    // Yaw 30°, pitch 10°, with a roll the head cannot do: pan 30, tilt 10.
    auto r = pan_tilt_targets(head, head_at(30, 10, 25), 0.0);
    EXPECT_NEAR(r.pan, 30, 1e-9);
    EXPECT_NEAR(r.tilt, 10, 1e-9);
    EXPECT_EQ(map_register(model.pan, r.pan).words.word[0], 1833);   // 500 + (30 + 90)·2000/180 = 1833.3
    EXPECT_EQ(map_register(model.tilt, r.tilt).words.word[0], 1611); // 1000 + (10 + 45)·1000/90 = 1611.1
    // Turning on through 180°: the pan continues relative to where the pan axis is (then the
    // limits at ±80° hold it).
    r = pan_tilt_targets(head, head_at(170, 0, 0), 30.0);
    EXPECT_NEAR(r.pan, 170, 1e-9);
    r = pan_tilt_targets(head, head_at(-170, 0, 0), r.pan);
    EXPECT_NEAR(r.pan, 190, 1e-9); // not −170: never the long way round
    const mapped_register<double> pan = map_register(model.pan, r.pan);
    EXPECT_TRUE(pan.limited);
    EXPECT_EQ(pan.words.word[0], 2389); // clamped at 80°: 500 + 170·2000/180 = 2388.9
    // The same orientation from a pan axis that stands at −100°: −170 is the short way.
    EXPECT_NEAR(pan_tilt_targets(head, head_at(-170, 0, 0), -100.0).pan, -170, 1e-9);

    // The same in the fixed-point player (Q3.29 rotations, Q16.16 degrees): within 0.005°.
    const output_entry<q16_16> fixed_head = output_entry_from<q16_16>(model);
    auto fixed_at = [&](double yaw, double pitch, double roll) {
        const auto q = head_at(yaw, pitch, roll);
        using kr::core::q3_29;
        return kr::core::quat<q3_29>{q3_29::from_double(q.w), q3_29::from_double(q.x), q3_29::from_double(q.y),
                                     q3_29::from_double(q.z)};
    };
    const auto f = pan_tilt_targets(fixed_head, fixed_at(30, 10, 25), q16_16(0));
    EXPECT_NEAR(f.pan.to_double(), 30, 0.005);
    EXPECT_NEAR(f.tilt.to_double(), 10, 0.005);
    EXPECT_NEAR(pan_tilt_targets(fixed_head, fixed_at(-170, 0, 0), q16_16(170)).pan.to_double(), 190, 0.005);
}

} // namespace
