// Opens every device a rig names, as the player's sinks and trigger inputs: Modbus TCP/RTU
// through libmodbus (each on its own I/O worker), GPIO through libgpiod 1.6, and the simulated
// device (records what it is sent; its inputs never change). Opening happens before the first
// tick and may block (connecting); a device that cannot be opened is a start-up error that
// names the device, where it is in the rig, and what went wrong.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "kr/hal/monotonic_clock.hpp"
#include "kr/firmware/player/output_sink.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/firmware/player/triggers.hpp"

namespace kr::player {

struct opened_devices {
    std::vector<std::unique_ptr<output_sink>> sinks;  ///< one per rig device; null if it drives nothing
    std::vector<std::shared_ptr<hal::input_bank>> inputs; ///< one per rig device; null if it has no inputs
    std::vector<std::shared_ptr<void>> keep_alive;     ///< simulated backends
    std::vector<class modbus_sink*> modbus;            ///< per rig device: its Modbus sink, if it is one
    std::vector<std::string> problems;                 ///< "rig.json: /devices/0 (\"board\"): …"
    /// Raw pointers for the player, in rig order.
    [[nodiscard]] std::vector<output_sink*> sink_pointers() const;
    /// A one-line description of each device's accounting for reports.
    [[nodiscard]] std::string details(std::size_t device) const;
};

/// Opens the devices and binds the rig's inputs into `trig`. Modbus links must come up within
/// each device's fault_after_ms (they keep reconnecting later, in the background).
[[nodiscard]] opened_devices open_rig_devices(const rig::rig_model& rig, const std::string& rig_file,
                                              const hal::monotonic_clock& clock, triggers& trig);

} // namespace kr::player
