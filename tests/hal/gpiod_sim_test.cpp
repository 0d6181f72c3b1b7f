// The libgpiod backend against a real kernel GPIO chip: gpio-sim in Debian's kernel, booted
// under qemu by tests/hal/gpio_sim/run.sh. This program runs inside that guest: outputs are
// read back through the simulator's sysfs, inputs are driven through its `pull` attribute.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "kr/hal/gpiod/gpiod_lines.hpp"

namespace {
using namespace kr::hal;
using kr::hal::gpiod::gpiod_inputs;
using kr::hal::gpiod::gpiod_outputs;

std::string sim_attribute(unsigned line, const char* name) {
    const char* dir = std::getenv("KR_GPIO_SIM_LINES");
    return std::string(dir ? dir : "/nonexistent") + "/sim_gpio" + std::to_string(line) + "/" + name;
}

int sim_value(unsigned line) {
    std::ifstream in(sim_attribute(line, "value"));
    int v = -1;
    in >> v;
    return v;
}

void set_pull(unsigned line, const char* pull) {
    std::ofstream out(sim_attribute(line, "pull"));
    out << pull;
}

TEST(GpiodOnGpioSim, OutputsReadBackThroughTheSimulator) {
    auto r = gpiod_outputs::open("gpiochip0", {0, 1, 2, 5});
    ASSERT_TRUE(r.bank) << r.message;
    digital_output_bank& bank = *r.bank;
    EXPECT_EQ(sim_value(0), 0); // requested low
    const std::array<bool, 4> a{true, false, true, true};
    ASSERT_EQ(bank.write(a), status::ok);
    EXPECT_EQ(sim_value(0), 1);
    EXPECT_EQ(sim_value(1), 0);
    EXPECT_EQ(sim_value(2), 1);
    EXPECT_EQ(sim_value(5), 1);
    const std::array<bool, 4> b{false, true, false, true};
    ASSERT_EQ(bank.write(b), status::ok);
    EXPECT_EQ(sim_value(0), 0);
    EXPECT_EQ(sim_value(1), 1);
    EXPECT_EQ(sim_value(2), 0);
}

TEST(GpiodOnGpioSim, InputEdgesFromThePullAttribute) {
    set_pull(9, "pull-down");
    auto r = gpiod_inputs::open("gpiochip0", {9, 10});
    ASSERT_TRUE(r.bank) << r.message;
    kr::hal::input_bank& bank = *r.bank;
    std::array<edge_event, 8> edges{};
    std::size_t n = 0;
    set_pull(9, "pull-up");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_EQ(bank.take_edges(edges, n), status::ok);
    ASSERT_EQ(n, 1u);
    EXPECT_EQ(edges[0].line, 0u); // index in the bank: line 9
    EXPECT_TRUE(edges[0].rising);
    std::array<bool, 2> levels{};
    ASSERT_EQ(bank.read(levels), status::ok);
    EXPECT_TRUE(levels[0]);
    set_pull(9, "pull-down");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_EQ(bank.take_edges(edges, n), status::ok);
    ASSERT_EQ(n, 1u);
    EXPECT_FALSE(edges[0].rising);
    EXPECT_GT(edges[0].at, 0);
}

TEST(GpiodOnGpioSim, DebounceIgnoresBounces) {
    set_pull(11, "pull-down");
    auto r = gpiod_inputs::open("gpiochip0", {11}, std::chrono::milliseconds(50));
    ASSERT_TRUE(r.bank) << r.message;
    // A press that bounces: up, down, up within a few ms.
    set_pull(11, "pull-up");
    set_pull(11, "pull-down");
    set_pull(11, "pull-up");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::array<edge_event, 8> edges{};
    std::size_t n = 0;
    ASSERT_EQ(static_cast<kr::hal::input_bank&>(*r.bank).take_edges(edges, n), status::ok);
    ASSERT_EQ(n, 1u);
    EXPECT_TRUE(edges[0].rising);
}

TEST(GpiodOnGpioSim, MissingChipOrLineIsAClearError) {
    auto chip = gpiod_outputs::open("gpiochip7", {0});
    EXPECT_FALSE(chip.bank);
    EXPECT_NE(chip.message.find("cannot open GPIO chip \"gpiochip7\": no such chip"), std::string::npos)
        << chip.message;
    auto line = gpiod_outputs::open("gpiochip0", {40});
    EXPECT_FALSE(line.bank);
    EXPECT_NE(line.message.find("there is no line 40"), std::string::npos) << line.message;
}

TEST(GpiodOnGpioSim, BusyLineIsReportedAndReleasedLinesAreFree) {
    auto first = gpiod_outputs::open("gpiochip0", {3});
    ASSERT_TRUE(first.bank) << first.message;
    auto second = gpiod_outputs::open("gpiochip0", {3});
    EXPECT_FALSE(second.bank);
    EXPECT_EQ(second.result, status::busy);
    EXPECT_NE(second.message.find("already in use"), std::string::npos) << second.message;
    first.bank.reset(); // released on destruction
    auto third = gpiod_outputs::open("gpiochip0", {3});
    EXPECT_TRUE(third.bank) << third.message;
}

} // namespace
