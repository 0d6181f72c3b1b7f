// The PCA9685 backend (hal/i2c/pca9685_output.hpp) against the simulated chip
// (hal/sim/sim_pca9685.hpp), which behaves as the NXP data sheet says: PRE_SCALE taken only
// asleep, block writes auto-incrementing only with AI, ALL_LED loading every channel, power-on
// values after a brown-out. The expected numbers are worked out here from the data sheet's
// formulas and register map, not from keyrig's encoder.
#include <gtest/gtest.h>

#include "kr/hal/i2c/pca9685_output.hpp"
#include "kr/hal/sim/sim_clock.hpp"
#include "kr/hal/sim/sim_pca9685.hpp"

namespace {

namespace pca = kr::hal::pca9685;
using kr::hal::sim::sim_pca9685;

TEST(Pca9685, PrescaleIsTheDataSheetsRoundedFormula) {
    // PRE_SCALE = round(25 MHz / (4096 × f)) − 1 (§7.3.5): 50 Hz → 122.07 → 121 (0x79); the
    // power-on value 0x1E is the data sheet's 200 Hz; 3 and 255 are the ends (1526 Hz, 24 Hz).
    EXPECT_EQ(pca::prescale_for(25e6, 50), 121);
    EXPECT_EQ(pca::prescale_for(25e6, 200), 0x1e);
    EXPECT_EQ(pca::prescale_for(25e6, 1526), 3);
    EXPECT_EQ(pca::prescale_for(25e6, 24), 253);
    EXPECT_EQ(pca::prescale_for(25e6, 1600), 3) << "3.81 rounds to 4: PRE_SCALE 3, the chip's 1526 Hz";
    EXPECT_FALSE(pca::prescale_for(25e6, 1800).has_value()) << "below 3";
    EXPECT_FALSE(pca::prescale_for(25e6, 23).has_value()) << "above 255";
    // A board whose oscillator measured 26.5 MHz, asked for 50 Hz: 26.5e6 / 204800 = 129.4 → 128.
    EXPECT_EQ(pca::prescale_for(26.5e6, 50), 128);
    EXPECT_NEAR(pca::actual_pwm_hz(25e6, 121), 50.0288, 1e-4);
}

TEST(Pca9685, PulsesAndDutiesBecomeOffCountsOrTheFullBits) {
    // 1500 µs at 25 MHz, PRE_SCALE 121: one count is 122 / 25 MHz = 4.88 µs → 307.4 → 307 = 0x133.
    EXPECT_EQ(pca::encode(pca::channel_kind::pulse_us, 1500, 25e6, 121), (pca::channel_bytes{0x00, 0x00, 0x33, 0x01}));
    // 1000 µs → 204.9 → 205 = 0xCD.
    EXPECT_EQ(pca::encode(pca::channel_kind::pulse_us, 1000, 25e6, 121), (pca::channel_bytes{0x00, 0x00, 0xcd, 0x00}));
    // 0 is fully off: bit 4 of LEDn_OFF_H (§7.3.3, table 7).
    EXPECT_EQ(pca::encode(pca::channel_kind::pulse_us, 0, 25e6, 121), (pca::channel_bytes{0x00, 0x00, 0x00, 0x10}));
    EXPECT_EQ(pca::encode(pca::channel_kind::duty, 0, 25e6, 121), (pca::channel_bytes{0x00, 0x00, 0x00, 0x10}));
    // A duty of 2048 counts: OFF at 0x800. 4095 and more: fully on, bit 4 of LEDn_ON_H.
    EXPECT_EQ(pca::encode(pca::channel_kind::duty, 2048, 25e6, 121), (pca::channel_bytes{0x00, 0x00, 0x00, 0x08}));
    EXPECT_EQ(pca::encode(pca::channel_kind::duty, 4095, 25e6, 121), (pca::channel_bytes{0x00, 0x10, 0x00, 0x00}));
    EXPECT_EQ(pca::encode(pca::channel_kind::unused, 1500, 25e6, 121), (pca::channel_bytes{0x00, 0x00, 0x00, 0x10}));
}

struct rig_of_chip {
    kr::hal::sim::sim_clock clock{1'000'000};
    sim_pca9685 chip;
    pca::settings s;
    explicit rig_of_chip(bool block = true) : chip(block) {
        for (std::size_t n : {0u, 1u, 2u, 5u}) {
            s.kinds[n] = pca::channel_kind::pulse_us;
        }
        s.kinds[9] = pca::channel_kind::duty;
        s.wait = [this](kr::core::micros us) { clock.advance(us); };
    }
};

TEST(Pca9685, StartUpSetsThePrescaleAsleepThenWakesAndEveryChannelIsKnown) {
    rig_of_chip r;
    r.chip.brown_out();
    pca::output out(r.chip, r.clock, r.s);
    ASSERT_EQ(out.initialise(), kr::hal::status::ok);
    // The chip model takes PRE_SCALE only asleep: 121 there means the sleep came first.
    EXPECT_EQ(r.chip.reg(0xfe), 121);
    EXPECT_EQ(r.chip.reg(0x00), 0x20) << "MODE1: awake, auto-increment, All Call off (RESTART cleared)";
    EXPECT_EQ(r.chip.reg(0x01), 0x04) << "MODE2: totem-pole";
    const auto& log = r.chip.transfers();
    ASSERT_GE(log.size(), 5U);
    EXPECT_EQ(log[0].reg, 0x00);
    EXPECT_EQ(log[0].bytes, std::vector<std::uint8_t>{0x30}) << "sleep + AI first";
    EXPECT_EQ(log[1].reg, 0xfe);
    EXPECT_EQ(log[4].bytes, std::vector<std::uint8_t>{0xa0}) << "then RESTART";
    for (std::size_t n = 0; n < 16; ++n) {
        EXPECT_EQ(r.chip.channel(n), (pca::channel_bytes{0, 0, 0, 0x10}))
            << "channel " << n << ": fully off until told";
    }
}

TEST(Pca9685, EachTickWritesOnlyWhatChangedInBlocksOfConsecutiveChannels) {
    rig_of_chip r;
    pca::output out(r.chip, r.clock, r.s);
    ASSERT_EQ(out.initialise(), kr::hal::status::ok);
    r.chip.clear_log();
    // Channels 0, 1, 2 and 5 change: two transfers (0–2 as 12 bytes at LED0, 5 as 4 at LED5).
    pca::frame& f = out.next_frame();
    f.clear();
    f.put(0, 1500);
    f.put(1, 1000);
    f.put(2, 2000);
    f.put(5, 1500);
    out.publish();
    EXPECT_TRUE(out.service());
    ASSERT_EQ(r.chip.transfers().size(), 2U);
    EXPECT_EQ(r.chip.transfers()[0].reg, 0x06);
    EXPECT_EQ(r.chip.transfers()[0].bytes.size(), 12U);
    EXPECT_EQ(r.chip.transfers()[1].reg, 0x06 + 4 * 5);
    EXPECT_EQ(r.chip.channel(0), (pca::channel_bytes{0x00, 0x00, 0x33, 0x01}));
    EXPECT_EQ(r.chip.channel(1), (pca::channel_bytes{0x00, 0x00, 0xcd, 0x00}));
    // 2000 µs → 409.8 → 410 = 0x19A.
    EXPECT_EQ(r.chip.channel(2), (pca::channel_bytes{0x00, 0x00, 0x9a, 0x01}));
    // The same words again: nothing to send. One changed: one 4-byte transfer.
    r.chip.clear_log();
    pca::frame& g = out.next_frame();
    g.clear();
    g.put(0, 1500);
    g.put(1, 1000);
    out.publish();
    (void)out.service();
    EXPECT_TRUE(r.chip.transfers().empty());
    pca::frame& h = out.next_frame();
    h.clear();
    h.put(1, 1100);
    out.publish();
    (void)out.service();
    ASSERT_EQ(r.chip.transfers().size(), 1U);
    EXPECT_EQ(r.chip.transfers()[0].bytes.size(), 4U);
    EXPECT_EQ(out.snapshot().written, 3U);
}

TEST(Pca9685, NineChannelsAreTwoTransfersAndAllSixteenAlikeAreOneAllLedWrite) {
    rig_of_chip r;
    for (auto& k : r.s.kinds) {
        k = pca::channel_kind::duty;
    }
    pca::output out(r.chip, r.clock, r.s);
    ASSERT_EQ(out.initialise(), kr::hal::status::ok);
    r.chip.clear_log();
    pca::frame& f = out.next_frame();
    f.clear();
    for (std::size_t n = 0; n < 9; ++n) {
        f.put(n, static_cast<std::uint16_t>(100 + n));
    }
    out.publish();
    (void)out.service();
    ASSERT_EQ(r.chip.transfers().size(), 2U) << "32 bytes (8 channels) is one transfer's most";
    EXPECT_EQ(r.chip.transfers()[0].bytes.size(), 32U);
    EXPECT_EQ(r.chip.transfers()[1].reg, 0x06 + 4 * 8);
    pca::frame& all = out.next_frame();
    all.clear();
    for (std::size_t n = 0; n < 16; ++n) {
        all.put(n, static_cast<std::uint16_t>(1000 + n));
    }
    out.publish();
    (void)out.service();
    // Every channel fully off at once (an e-stop "off"): the ALL_LED registers, 4 bytes.
    r.chip.clear_log();
    pca::frame& g = out.next_frame();
    g.clear();
    for (std::size_t n = 0; n < 16; ++n) {
        g.put(n, 0);
    }
    out.publish();
    (void)out.service();
    ASSERT_EQ(r.chip.transfers().size(), 1U);
    EXPECT_EQ(r.chip.transfers()[0].reg, 0xfa);
    for (std::size_t n = 0; n < 16; ++n) {
        EXPECT_EQ(r.chip.channel(n), (pca::channel_bytes{0, 0, 0, 0x10})) << "channel " << n;
    }
}

TEST(Pca9685, ABrownOutIsFoundByMode1AndTheChipIsSetUpAndRewritten) {
    rig_of_chip r;
    pca::output out(r.chip, r.clock, r.s);
    ASSERT_EQ(out.initialise(), kr::hal::status::ok);
    auto tick = [&](std::uint16_t jaw) {
        pca::frame& f = out.next_frame();
        f.clear();
        f.put(0, jaw);
        f.put(5, 1500);
        f.put(9, 2048);
        out.publish();
        (void)out.service();
        r.clock.advance(10'000);
    };
    for (int i = 0; i < 20; ++i) {
        tick(1500);
    }
    r.chip.brown_out(); // asleep, prescale 0x1E, every channel off — while the show holds still
    for (int i = 0; i < 15; ++i) {
        tick(1500); // nothing changes in the frames: only MODE1's check (every 100 ms) can tell
    }
    EXPECT_EQ(out.snapshot().mode1_lost, 1U);
    EXPECT_EQ(out.snapshot().setups, 2U);
    EXPECT_EQ(r.chip.reg(0xfe), 121) << "the prescale back";
    EXPECT_EQ(r.chip.reg(0x00), 0x20);
    EXPECT_EQ(r.chip.channel(0), (pca::channel_bytes{0x00, 0x00, 0x33, 0x01})) << "unchanged channels rewritten";
    EXPECT_EQ(r.chip.channel(5), (pca::channel_bytes{0x00, 0x00, 0x33, 0x01}));
    EXPECT_EQ(r.chip.channel(9), (pca::channel_bytes{0x00, 0x00, 0x00, 0x08}));
    EXPECT_EQ(out.snapshot().errors, 0U);
}

TEST(Pca9685, AFailedTransferDropsTheFrameAndTheNextSetsTheChipUpAgain) {
    rig_of_chip r;
    pca::output out(r.chip, r.clock, r.s);
    ASSERT_EQ(out.initialise(), kr::hal::status::ok);
    r.chip.fail_next(1);
    pca::frame& f = out.next_frame();
    f.clear();
    f.put(0, 1500);
    out.publish();
    (void)out.service();
    EXPECT_EQ(out.snapshot().dropped_error, 1U);
    EXPECT_EQ(out.snapshot().errors, 1U);
    r.chip.unplug(true);
    pca::frame& g = out.next_frame();
    g.clear();
    g.put(0, 1600);
    out.publish();
    (void)out.service();
    EXPECT_EQ(out.snapshot().written, 0U) << "nothing written while the chip is gone";
    r.chip.unplug(false);
    r.chip.brown_out();
    pca::frame& h = out.next_frame();
    h.clear();
    h.put(0, 1500);
    out.publish();
    (void)out.service();
    EXPECT_EQ(out.snapshot().written, 1U);
    EXPECT_EQ(r.chip.reg(0xfe), 121) << "set up again before the frame";
    EXPECT_EQ(r.chip.channel(0), (pca::channel_bytes{0x00, 0x00, 0x33, 0x01}));
    const auto c = out.snapshot();
    EXPECT_EQ(c.published, c.written + c.dropped()) << "every frame accounted for";
}

TEST(Pca9685, AnAdapterWithoutBlockWritesGetsTheSameRegistersByteByByte) {
    rig_of_chip block, bytes(false);
    pca::output a(block.chip, block.clock, block.s), b(bytes.chip, bytes.clock, bytes.s);
    ASSERT_EQ(a.initialise(), kr::hal::status::ok);
    ASSERT_EQ(b.initialise(), kr::hal::status::ok);
    for (pca::output* o : {&a, &b}) {
        pca::frame& f = o->next_frame();
        f.clear();
        f.put(0, 1234);
        f.put(1, 1800);
        f.put(9, 100);
        o->publish();
        (void)o->service();
    }
    for (std::uint8_t reg = 0; reg < 0xff; ++reg) {
        EXPECT_EQ(block.chip.reg(reg), bytes.chip.reg(reg)) << "register " << int{reg};
    }
    for (const auto& t : bytes.chip.transfers()) {
        EXPECT_FALSE(t.block);
    }
}

} // namespace
