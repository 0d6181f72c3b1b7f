// A player on the simulated HAL in virtual time: one sim device with a register bus, output
// lines and input lines, the player and its tick loop, and helpers to read back what the
// device received.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "kr/firmware/boards/linux/simulated_device.hpp"
#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/hal/sim/sim_clock.hpp"
#include "kr/hal/sim/sim_inputs.hpp"
#include "kr/hal/sim/sim_outputs.hpp"
#include "kr/hal/sim/sim_register_bus.hpp"

namespace kr::test {

inline show::show_model show_from(const std::string& text) {
    show::show_load_result r = show::load_show_text(text, "test-show.json");
    EXPECT_TRUE(r.show.has_value()) << (r.problems.empty() ? "" : r.problems[0].message);
    return r.show.value_or(show::show_model{});
}

inline rig::rig_model rig_from(const std::string& text) {
    rig::rig_load_result r = rig::load_rig_text(text, "test-rig.json");
    EXPECT_TRUE(r.rig.has_value()) << (r.problems.empty() ? "" : r.problems[0].pointer + ": " + r.problems[0].message);
    return r.rig.value_or(rig::rig_model{});
}

/// One register's value over time, as the simulated bus received it.
struct sample_point {
    core::micros at;
    int value;
};

class sim_rig {
public:
    /// Every device of the rig is simulated: device i gets bus unit(s) as its outputs name them.
    sim_rig(const std::string& show_text, const std::string& rig_text, player::player_options options = {})
        : show(show_from(show_text)), rig(rig_from(rig_text)), inputs(clock, 8) {
        for (const rig::device_model& d : rig.devices) {
            player::simulated_device sim = player::simulate_device(rig, d.name, clock);
            buses.push_back(sim.bus);
            line_banks.push_back(sim.lines);
            sinks.push_back(std::move(sim.sink));
        }
        // Inputs: start on line 0, stop on 1, e-stop on 2, reset on 3 when the rig has them.
        bind(rig.inputs.start, player::trigger_role::start, 0);
        bind(rig.inputs.stop, player::trigger_role::stop, 1);
        bind(rig.inputs.estop, player::trigger_role::estop, 2);
        bind(rig.inputs.reset, player::trigger_role::reset, 3);
        std::vector<player::output_sink*> raw;
        for (auto& s : sinks) {
            raw.push_back(s.get());
        }
        the_player = std::make_unique<player::player>(show, rig, raw, trig, options, rig.rate_hz);
        loop = std::make_unique<player::tick_loop>(clock, *the_player, rig.rate_hz);
    }

    /// Runs to the end (or until `stop_at` µs of loop time, when the player is asked to stop).
    void run(core::micros duration = 0) {
        std::atomic<bool> never{false};
        loop->run(never, duration, {});
    }

    /// The values register `address` (unit `unit`) of device `device` received, in order.
    [[nodiscard]] std::vector<sample_point> series(std::uint16_t address, std::size_t device = 0,
                                                   std::uint8_t unit = 1) const {
        std::vector<sample_point> out;
        for (const hal::sim::recorded_write& w : buses.at(device)->writes()) {
            if (w.coils || w.unit != unit || address < w.address || address >= w.address + w.values.size()) {
                continue;
            }
            out.push_back({w.at, w.values[address - w.address]});
        }
        return out;
    }

    show::show_model show;
    rig::rig_model rig;
    hal::sim::sim_clock clock;
    hal::sim::sim_inputs inputs;
    std::vector<std::shared_ptr<hal::sim::sim_register_bus>> buses;
    std::vector<std::shared_ptr<hal::sim::sim_digital_outputs>> line_banks;
    std::vector<std::unique_ptr<player::output_sink>> sinks;
    player::triggers trig;
    std::unique_ptr<player::player> the_player;
    std::unique_ptr<player::tick_loop> loop;

private:
    void bind(const rig::input_model& in, player::trigger_role role, std::uint32_t line) {
        if (in.present) {
            trig.bind(role, {&inputs, line, in.active_high, core::micros_from_seconds(in.debounce_ms * 1e-3)});
        }
    }
};

} // namespace kr::test
