#include "kr/firmware/boards/linux/simulated_device.hpp"

#include "kr/firmware/boards/linux/direct_sink.hpp"
#include "kr/firmware/player/player.hpp"

namespace kr::player {

simulated_device simulate_device(const rig::rig_model& rig, const std::string& device,
                                 const hal::monotonic_clock& clock) {
    simulated_device d;
    d.bus = std::make_shared<hal::sim::sim_register_bus>(clock);
    for (int unit = 0; unit < 256; ++unit) {
        d.bus->add_unit(static_cast<std::uint8_t>(unit)); // every unit answers: nothing to configure
    }
    const std::size_t line_count = player::line_offsets(rig, device).size();
    d.lines = std::make_shared<hal::sim::sim_digital_outputs>(clock, line_count);
    d.sink = std::make_unique<direct_sink>(d.bus.get(), line_count ? d.lines.get() : nullptr,
                                           std::vector<std::shared_ptr<void>>{d.bus, d.lines});
    return d;
}

} // namespace kr::player
