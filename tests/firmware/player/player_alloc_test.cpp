// The tick allocates nothing: a 60-second show (scalar, vec3 and quat channels on register,
// RGB, pan-tilt, coil and line outputs, every one with limits) played through the tick loop at
// 1 kHz, with every heap allocation of the program counted.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/hal/sim/sim_clock.hpp"
#include "support/allocation_counter.hpp"

namespace {

// Counts what it is given and keeps the last words, like a device would, without allocating.
class counting_sink final : public kr::player::output_sink {
public:
    std::uint64_t registers = 0, coils = 0, lines = 0;
    kr::player::sink_counters c;

private:
    void do_begin_frame() noexcept override {}
    void do_set_register(std::uint8_t, std::uint16_t, std::uint16_t) noexcept override { ++registers; }
    void do_set_coil(std::uint8_t, std::uint16_t, bool) noexcept override { ++coils; }
    void do_set_line(std::size_t, bool) noexcept override { ++lines; }
    void do_publish() noexcept override { ++c.published, ++c.written; }
    kr::player::sink_counters do_counters() const noexcept override { return c; }
    void do_release() noexcept override {}
};

// Inputs that never change: polled every tick without allocating.
class quiet_inputs final : public kr::hal::input_bank {
    std::size_t do_line_count() const noexcept override { return 4; }
    kr::hal::status do_read(std::span<bool> levels) noexcept override {
        for (bool& l : levels)
            l = false;
        return kr::hal::status::ok;
    }
    kr::hal::status do_take_edges(std::span<kr::hal::edge_event>, std::size_t& count) noexcept override {
        count = 0;
        return kr::hal::status::ok;
    }
};

TEST(PlayerAllocation, TheTickLoopAllocatesNothingOverAMinuteAt1kHz) {
    const auto show = kr::show::load_show_text(R"({"keyrig": 1, "name": "mix", "channels": [
      {"name": "jaw", "type": "scalar", "interp": "bezier",
       "keys": [{"t": 0, "v": 0}, {"t": 20, "v": 30}, {"t": 40, "v": 5}, {"t": 60, "v": 20}]},
      {"name": "eyes", "type": "vec3", "interp": "catmull_rom",
       "keys": [{"t": 0, "v": [0, 0, 0]}, {"t": 30, "v": [1, 0.5, 0.2]}, {"t": 60, "v": [0, 1, 0]}]},
      {"name": "neck", "type": "quat", "interp": "slerp",
       "keys": [{"t": 0, "q": [1, 0, 0, 0]}, {"t": 30, "euler": {"order": "ZYX", "deg": [60, 20, 0]}},
                {"t": 60, "euler": {"order": "ZYX", "deg": [-170, -10, 0]}}]},
      {"name": "valve", "type": "scalar", "interp": "step", "keys": [{"t": 0, "v": 0}, {"t": 10, "v": 1}, {"t": 50, "v": 0}]}]})",
                                               "mix.json");
    const auto rig = kr::rig::load_rig_text(R"({"keyrig_rig": 1, "rate_hz": 1000,
      "devices": [{"name": "bus", "type": "sim"}, {"name": "pins", "type": "sim"}],
      "inputs": {"start": {"device": "pins", "line": 0}, "estop": {"device": "pins", "line": 2}},
      "outputs": [
        {"channel": "jaw", "device": "bus", "register": 1, "limits": {"min": 0, "max": 40}, "safe": 0,
         "max_speed": 50, "max_acceleration": 200, "map": {"in": [0, 40], "out": [1000, 2000]}},
        {"channel": "eyes", "device": "bus", "registers": [10, 11, 12], "gamma": 2.2, "max_speed": 2,
         "map": {"in": [0, 1], "out": [0, 65535]}},
        {"channel": "neck", "device": "bus", "axes": {"pan": "Z", "tilt": "Y"},
         "pan": {"register": 20, "format": "f32", "limits": {"min": -170, "max": 170}, "max_speed": 90, "max_acceleration": 360, "safe": 0},
         "tilt": {"register": 22, "format": "s16", "limits": {"min": -30, "max": 30}, "max_speed": 60, "safe": 0}},
        {"channel": "valve", "device": "bus", "coil": 5, "min_on_ms": 100},
        {"channel": "valve", "device": "pins", "line": 7}]})",
                                            "mix.rig.json");
    ASSERT_TRUE(show.show && rig.rig);
    counting_sink bus, pins;
    quiet_inputs inputs;
    kr::player::triggers trig;
    trig.bind(kr::player::trigger_role::start, {&inputs, 0, true, 20'000});
    trig.bind(kr::player::trigger_role::estop, {&inputs, 2, true, 0});
    kr::player::player p(*show.show, *rig.rig, {&bus, &pins}, trig, {}, 1000);
    kr::hal::sim::sim_clock clock;
    kr::player::tick_loop loop(clock, p, 1000);
    std::atomic<bool> stop{false};
    p.request_start();
    const long before = kr::test::allocations();
    loop.run(stop, 65'000'000, [](const kr::player::loop_stats&) {}); // then asked to stop
    const long during = kr::test::allocations() - before;
    EXPECT_EQ(during, 0);
    const long probe = kr::test::allocations();
    auto* counted = new int(1); // the counter does count: a test that could not fail proves nothing
    EXPECT_GT(kr::test::allocations(), probe);
    delete counted;
    EXPECT_EQ(p.state(), kr::player::player_state::done);
    EXPECT_GE(loop.stats().ticks, 60'000u);
    EXPECT_GE(bus.registers, 60'000u * 7) << "jaw, 3 eyes, pan (2 words), tilt every tick";
    EXPECT_GE(pins.lines, 60'000u);
}

} // namespace
