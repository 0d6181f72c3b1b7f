// The simulated HAL: virtual time, recorded writes, scripted inputs and faults — the test bed
// of the player. Every behaviour the player's tests will lean on is pinned here.
#include <gtest/gtest.h>

#include <array>

#include "kr/hal/sim/sim_clock.hpp"
#include "kr/hal/sim/sim_inputs.hpp"
#include "kr/hal/sim/sim_outputs.hpp"
#include "kr/hal/sim/sim_register_bus.hpp"

namespace {
using namespace kr::hal;
using namespace kr::hal::sim;

TEST(SimClock, MovesOnlyWhenToldAndNeverBack) {
    sim_clock c(1000);
    EXPECT_EQ(c.now(), 1000);
    EXPECT_EQ(c.now(), 1000);
    c.advance(500);
    EXPECT_EQ(c.now(), 1500);
    c.advance(-100);
    c.advance_to(200);
    EXPECT_EQ(c.now(), 1500);
}

TEST(SimClock, SleepUntilJumpsToTheDeadline) {
    sim_clock c;
    monotonic_clock& as_clock = c;
    EXPECT_EQ(as_clock.sleep_until(10'000), status::ok);
    EXPECT_EQ(as_clock.now(), 10'000);
    EXPECT_EQ(as_clock.sleep_until(5'000), status::ok); // already passed: returns at once
    EXPECT_EQ(as_clock.now(), 10'000);
}

TEST(SimOutputs, RecordsEveryFrameWithItsTime) {
    sim_clock c;
    sim_digital_outputs out(c, 3);
    digital_output_bank& bank = out;
    const std::array<bool, 3> a{true, false, true}, b{false, false, true};
    EXPECT_EQ(bank.write(a), status::ok);
    c.advance(10'000);
    EXPECT_EQ(bank.write(b), status::ok);
    ASSERT_EQ(out.frames().size(), 2u);
    EXPECT_EQ(out.frames()[0].at, 0);
    EXPECT_EQ(out.frames()[1].at, 10'000);
    EXPECT_EQ(out.frames()[1].values, (std::vector<bool>{false, false, true}));
}

TEST(SimOutputs, WrongFrameSizeIsInvalidAndNotRecorded) {
    sim_clock c;
    sim_servo_outputs out(c, 2);
    servo_output_bank& bank = out;
    const std::array<std::uint16_t, 3> three{1500, 1500, 1500};
    EXPECT_EQ(bank.write(three), status::invalid);
    EXPECT_TRUE(out.frames().empty());
}

TEST(SimOutputs, StuckLineKeepsItsLevel) {
    sim_clock c;
    sim_digital_outputs out(c, 2);
    out.stick(1, true);
    const std::array<bool, 2> off{false, false};
    EXPECT_EQ(static_cast<digital_output_bank&>(out).write(off), status::ok);
    EXPECT_EQ(out.levels(), (std::vector<bool>{false, true}));
}

TEST(SimOutputs, ScriptedFaultWindow) {
    sim_clock c;
    sim_servo_outputs out(c, 1);
    out.faults().add(1000, 2000, status::timeout);
    servo_output_bank& bank = out;
    const std::array<std::uint16_t, 1> v{1200};
    EXPECT_EQ(bank.write(v), status::ok);
    c.advance_to(1000);
    EXPECT_EQ(bank.write(v), status::timeout);
    c.advance_to(1999);
    EXPECT_EQ(bank.write(v), status::timeout);
    c.advance_to(2000);
    EXPECT_EQ(bank.write(v), status::ok);
    EXPECT_EQ(out.frames().size(), 2u);
}

TEST(SimRegisterBus, StoresAndRecordsWrites) {
    sim_clock c;
    sim_register_bus bus(c);
    bus.add_unit(1);
    register_bus& b = bus;
    const std::array<std::uint16_t, 3> regs{1000, 1500, 2000};
    c.advance_to(40);
    EXPECT_EQ(b.write_registers(1, 10, regs), status::ok);
    const std::array<bool, 2> coils{true, false};
    EXPECT_EQ(b.write_coils(1, 5, coils), status::ok);
    EXPECT_EQ(bus.holding_register(1, 11), 1500);
    EXPECT_TRUE(bus.coil(1, 5));
    ASSERT_EQ(bus.writes().size(), 2u);
    EXPECT_EQ(bus.writes()[0].at, 40);
    EXPECT_EQ(bus.writes()[0].address, 10);
    EXPECT_TRUE(bus.writes()[1].coils);
}

TEST(SimRegisterBus, UnknownUnitTimesOutIllegalAddressAnswersException) {
    sim_clock c;
    sim_register_bus bus(c);
    bus.add_unit(1);
    bus.make_illegal(1, 100, 199);
    register_bus& b = bus;
    const std::array<std::uint16_t, 2> regs{1, 2};
    EXPECT_EQ(b.write_registers(7, 0, regs), status::timeout);
    EXPECT_EQ(b.write_registers(1, 99, regs), status::exception_reply); // touches 100
    EXPECT_EQ(b.write_registers(1, 98, regs), status::ok);
    EXPECT_EQ(b.write_registers(1, 65535, regs), status::invalid); // past the address space
    EXPECT_EQ(bus.writes().size(), 1u);
}

TEST(SimRegisterBus, DisconnectWindowPerUnit) {
    sim_clock c;
    sim_register_bus bus(c);
    bus.add_unit(1);
    bus.add_unit(2);
    bus.faults(2).add(0, 500, status::disconnected);
    register_bus& b = bus;
    const std::array<std::uint16_t, 1> r{7};
    EXPECT_EQ(b.write_registers(1, 0, r), status::ok);
    EXPECT_EQ(b.write_registers(2, 0, r), status::disconnected);
    c.advance_to(500);
    EXPECT_EQ(b.write_registers(2, 0, r), status::ok);
}

TEST(SimInputs, ScriptedPressArrivesAsTwoTimedEdges) {
    sim_clock c;
    sim_inputs in(c, 2);
    in.press(2'500'000, 1, 50'000);
    input_bank& bank = in;
    std::array<edge_event, 4> edges{};
    std::size_t n = 99;
    EXPECT_EQ(bank.take_edges(edges, n), status::ok);
    EXPECT_EQ(n, 0u); // nothing yet
    c.advance_to(2'600'000);
    EXPECT_EQ(bank.take_edges(edges, n), status::ok);
    ASSERT_EQ(n, 2u);
    EXPECT_EQ(edges[0].line, 1u);
    EXPECT_TRUE(edges[0].rising);
    EXPECT_EQ(edges[0].at, 2'500'000);
    EXPECT_FALSE(edges[1].rising);
    EXPECT_EQ(edges[1].at, 2'550'000);
    EXPECT_EQ(bank.take_edges(edges, n), status::ok);
    EXPECT_EQ(n, 0u); // taken once
}

TEST(SimInputs, LevelsFollowTheScriptAndEdgesWaitForRoom) {
    sim_clock c;
    sim_inputs in(c, 1);
    for (int i = 0; i < 6; ++i) {
        in.script(100 * (i + 1), 0, i % 2 == 0);
    }
    input_bank& bank = in;
    c.advance_to(1000);
    std::array<bool, 1> level{};
    EXPECT_EQ(bank.read(level), status::ok);
    EXPECT_FALSE(level[0]); // last change (at 600) was to low
    std::array<edge_event, 4> edges{};
    std::size_t n = 0;
    EXPECT_EQ(bank.take_edges(edges, n), status::ok);
    EXPECT_EQ(n, 4u);
    EXPECT_EQ(bank.take_edges(edges, n), status::ok);
    EXPECT_EQ(n, 2u); // the rest, oldest first
    EXPECT_EQ(edges[0].at, 500);
}

TEST(SimInputs, StuckLineNeverChanges) {
    sim_clock c;
    sim_inputs in(c, 1);
    in.stick(0, true);
    in.press(10, 0, 10);
    c.advance_to(100);
    std::array<bool, 1> level{};
    std::array<edge_event, 2> edges{};
    std::size_t n = 0;
    input_bank& bank = in;
    EXPECT_EQ(bank.read(level), status::ok);
    EXPECT_TRUE(level[0]);
    EXPECT_EQ(bank.take_edges(edges, n), status::ok);
    EXPECT_EQ(n, 0u);
}

} // namespace
