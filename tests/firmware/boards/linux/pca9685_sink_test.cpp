// A play on a PCA9685 board, in virtual time: the player's frames through the PCA9685 sink and
// its worker (stepped after each tick) into the simulated chip, tick by tick against the words
// keyrig sim's simulated device receives for the same show and rig — each converted to the
// chip's counts here by the data sheet's formula (count = pulse × 25 MHz / (PRE_SCALE + 1),
// rounded). Then an e-stop with "off": every channel's full-off bit.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <map>

#include "kr/firmware/boards/linux/pca9685_sink.hpp"
#include "kr/firmware/boards/linux/simulated_device.hpp"
#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/hal/sim/sim_clock.hpp"
#include "kr/hal/sim/sim_pca9685.hpp"

namespace {

using kr::core::micros;

const char* const rig_text = R"({"keyrig_rig": 1, "rate_hz": 100,
    "devices": [{"name": "servos", "type": "pca9685", "bus": "/dev/i2c-9", "address": 64, "pwm_hz": 50}],
    "outputs": [
      {"channel": "jaw", "device": "servos", "pwm": 0, "map": {"in": [0, 45], "out": [1000, 2000]},
       "limits": {"min": 0, "max": 40}, "max_speed": 60, "max_acceleration": 600, "safe": 0, "estop": "off"},
      {"channel": "glow", "device": "servos", "pwm": 3, "duty": true, "gamma": 2.2, "safe": 0, "estop": "off"}]})";
const char* const show_text = R"({"keyrig": 1, "channels": [
    {"name": "jaw", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 40}, {"t": 2, "v": 10}]},
    {"name": "glow", "type": "scalar", "interp": "linear", "keys": [{"t": 0, "v": 0}, {"t": 2, "v": 1}]}]})";

/// The four LEDn bytes the data sheet gives for a channel's word: a pulse in µs, or a duty in
/// counts; 0 is fully off (bit 4 of OFF_H), a duty of 4095 fully on (bit 4 of ON_H).
std::array<std::uint8_t, 4> data_sheet_bytes(bool pulse, std::uint16_t word) {
    if (word == 0) {
        return {0, 0, 0, 0x10};
    }
    const long count = pulse ? std::lround(word * 25e6 / (122 * 1e6)) : word;
    if (!pulse && count >= 4095) {
        return {0, 0x10, 0, 0};
    }
    return {0, 0, static_cast<std::uint8_t>(count & 0xff), static_cast<std::uint8_t>(count >> 8)};
}

struct loaded {
    kr::rig::rig_model rig;
    kr::show::show_model show;
    loaded() {
        auto r = kr::rig::load_rig_text(rig_text, "pca.rig.json");
        EXPECT_TRUE(r.rig) << r.problems[0].to_string();
        rig = *r.rig;
        auto s = kr::show::load_show_text(show_text, "pca.json");
        EXPECT_TRUE(s.show);
        show = *s.show;
    }
};

/// Runs `seconds` of the show on `sink`; after each tick `after(k)`; an e-stop after tick `estop_at`.
void play(const loaded& l, kr::hal::sim::sim_clock& clock, kr::player::output_sink& sink, double seconds,
          std::int64_t estop_at, const std::function<void(std::int64_t)>& after) {
    kr::player::triggers trig;
    kr::player::player_options po;
    po.hold_at_end = true; // the e-stop comes after the show's end, its last pose held
    kr::player::player p(l.show, l.rig, {&sink}, trig, po, 100);
    kr::player::tick_loop loop(clock, p, 100);
    std::atomic<bool> stop{false};
    loop.set_after_tick([&](std::int64_t k, micros) {
        if (k == estop_at) {
            trig.command(kr::player::trigger_role::estop);
        }
        after(k);
        if (k >= static_cast<std::int64_t>(seconds * 100)) {
            stop = true;
        }
    });
    loop.run(stop, 0, {});
}

TEST(Pca9685Play, TheChipsRegistersAreKeyrigSimsWordsTickByTickAndAnEstopTurnsEveryChannelOff) {
    const loaded l;
    // keyrig sim's device: the words of channel 0 (jaw, µs) and 3 (glow, counts) after each tick.
    std::map<std::int64_t, std::array<std::uint16_t, 2>> words;
    {
        kr::hal::sim::sim_clock clock{1'000'000};
        kr::player::simulated_device dev = kr::player::simulate_device(l.rig, "servos", clock);
        std::array<std::uint16_t, 2> now{};
        std::size_t seen = 0;
        play(l, clock, *dev.sink, 3, 250, [&](std::int64_t k) {
            const auto& w = dev.bus->writes();
            for (; seen < w.size(); ++seen) {
                for (std::size_t i = 0; i < w[seen].values.size(); ++i) {
                    const std::size_t a = w[seen].address + i;
                    if (a == 0 || a == 3) {
                        now[a == 0 ? 0 : 1] = w[seen].values[i];
                    }
                }
            }
            words[k] = now;
        });
    }
    // The same show on the chip.
    kr::hal::sim::sim_clock clock{1'000'000};
    auto chip = std::make_shared<kr::hal::sim::sim_pca9685>();
    kr::hal::pca9685::settings s = kr::player::pca9685_settings_for(l.rig, "servos");
    s.wait = [](micros) {};
    kr::player::pca9685_sink sink(chip, clock, s, kr::player::pca9685_sink::worker::stepped);
    ASSERT_EQ(sink.initialise(), kr::hal::status::ok);
    EXPECT_EQ(chip->reg(0xfe), 121);
    int compared = 0, moving = 0, after_estop = 0;
    std::uint16_t last_jaw = 0;
    play(l, clock, sink, 3, 250, [&](std::int64_t k) {
        (void)sink.service();
        const auto& w = words.at(k);
        if (k < 250) {
            ASSERT_EQ(chip->channel(0), data_sheet_bytes(true, w[0])) << "jaw at tick " << k << ", " << w[0] << " µs";
            ASSERT_EQ(chip->channel(3), data_sheet_bytes(false, w[1])) << "glow at tick " << k;
            ++compared;
            moving += w[0] != last_jaw ? 1 : 0;
            last_jaw = w[0];
        }
        if (k > 252) {
            ++after_estop;
            for (std::size_t n = 0; n < 16; ++n) {
                ASSERT_EQ(chip->channel(n)[3] & 0x10, 0x10) << "channel " << n << " fully off after the e-stop";
            }
        }
    });
    EXPECT_GE(compared, 240);
    EXPECT_GE(after_estop, 40);
    EXPECT_GT(moving, 100) << "the jaw moved: the comparison is of a moving show";
    EXPECT_EQ(sink.counters().errors, 0U);
}

} // namespace

namespace {

TEST(Pca9685Play, ABoardThatStopsAnsweringIsLostAfterItsToleranceAndTheShowStops) {
    // The rig's board: fault_after_ms 1000 (the default), on_fault stop. Unplugged at 1.0 s of
    // the run: no frame is written from then on, and 1 s later the player calls it lost.
    const loaded l;
    kr::hal::sim::sim_clock clock{1'000'000};
    auto chip = std::make_shared<kr::hal::sim::sim_pca9685>();
    kr::hal::pca9685::settings s = kr::player::pca9685_settings_for(l.rig, "servos");
    s.wait = [](micros) {};
    kr::player::pca9685_sink sink(chip, clock, s, kr::player::pca9685_sink::worker::stepped);
    ASSERT_EQ(sink.initialise(), kr::hal::status::ok);
    kr::player::triggers trig;
    kr::player::player_options po;
    po.hold_at_end = true;
    kr::player::player p(l.show, l.rig, {&sink}, trig, po, 100);
    kr::player::tick_loop loop(clock, p, 100);
    std::atomic<bool> stop{false};
    std::int64_t unplugged_at = -1, lost_at = -1;
    loop.set_after_tick([&](std::int64_t k, micros) {
        (void)sink.service();
        if (unplugged_at < 0 && clock.now() >= 2'000'000) {
            chip->unplug(true);
            unplugged_at = k;
        }
        if (lost_at < 0 && p.device(0).lost) {
            lost_at = k;
        }
        if (k > 600) {
            stop = true;
        }
    });
    loop.run(stop, 0, {});
    ASSERT_GE(unplugged_at, 0);
    ASSERT_GE(lost_at, 0) << "never lost";
    EXPECT_NEAR(static_cast<double>(lost_at - unplugged_at), 100, 3) << "lost after its 1000 ms, not before";
    EXPECT_EQ(p.state(), kr::player::player_state::fault);
    EXPECT_GT(sink.details().errors, 0U);
    EXPECT_GT(sink.details().dropped_error, 0U);
}

} // namespace
