// A simulated stand-in for one rig device (hal/sim): a register bus on which every unit answers
// and every write is recorded with its time, and the device's output lines, behind one sink.
// keyrig play uses it for devices of type "sim", keyrig sim for every device, the tests to read
// back what a device was sent.
#pragma once

#include <memory>
#include <string>

#include "kr/firmware/player/output_sink.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/hal/monotonic_clock.hpp"
#include "kr/hal/sim/sim_outputs.hpp"
#include "kr/hal/sim/sim_register_bus.hpp"

namespace kr::player {

struct simulated_device {
    std::shared_ptr<hal::sim::sim_register_bus> bus;
    std::shared_ptr<hal::sim::sim_digital_outputs> lines; ///< the device's line outputs, in rig order
    std::unique_ptr<output_sink> sink;                    ///< writes to both; keeps them alive
};

[[nodiscard]] simulated_device simulate_device(const rig::rig_model& rig, const std::string& device,
                                               const hal::monotonic_clock& clock);

} // namespace kr::player
