// Opens every device a rig names, as the player's sinks and trigger inputs: Modbus TCP/RTU
// through libmodbus (each on its own I/O worker thread), GPIO through libgpiod 1.6, and the
// simulated device (records what it is sent; its inputs never change), PCA9685 boards
// through i2c-dev (set up at open; each on its own I/O worker thread). Opening happens before
// the first tick and may block (connecting); a device that cannot be opened is a start-up error
// that names the device, where it is in the rig, and what went wrong — as is a device whose
// backend this keyrig was built without (KEYRIG_MODBUS=OFF, KEYRIG_GPIOD=OFF).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "kr/firmware/boards/linux/modbus_sink.hpp"
#include "kr/firmware/boards/linux/pca9685_sink.hpp"
#include "kr/firmware/player/output_sink.hpp"
#include "kr/firmware/player/triggers.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/hal/input_bank.hpp"
#include "kr/hal/monotonic_clock.hpp"

namespace kr::player {

/// One rig device, opened.
struct opened_device {
    std::unique_ptr<output_sink> sink;       ///< null if it drives nothing
    std::shared_ptr<hal::input_bank> inputs; ///< null if it has no inputs
    modbus_sink* modbus = nullptr;           ///< the sink, when it is a Modbus one
    pca9685_sink* pca9685 = nullptr;         ///< the sink, when it is a PCA9685 board
};

struct opened_devices {
    std::vector<opened_device> devices; ///< in rig order
    std::vector<std::string> problems;  ///< "rig.json: /devices/0 (\"board\"): …"
    /// Raw pointers for the player, in rig order.
    [[nodiscard]] std::vector<output_sink*> sink_pointers() const;
    /// A one-line description of a device's accounting for reports ("" if there is nothing more
    /// to say than the sink's counters).
    [[nodiscard]] std::string details(std::size_t device) const;
    /// The same counters by name ("requests", "dropped_timeout", …), for --status json; empty for
    /// devices that keep none (GPIO, sim).
    [[nodiscard]] std::vector<std::pair<std::string, std::uint64_t>> detail_counts(std::size_t device) const;
    /// Lets go of every device (lines released, links closed).
    void release_all() noexcept;
};

/// Opens the devices and binds the rig's inputs into `trig`. Modbus links must come up within
/// each device's fault_after_ms (they keep reconnecting later, in the background).
[[nodiscard]] opened_devices open_rig_devices(const rig::rig_model& rig, const std::string& rig_file,
                                              const hal::monotonic_clock& clock, triggers& trig);

} // namespace kr::player
