// A sink that writes in the tick itself, for backends whose writes never block: the simulated
// devices, and GPIO lines (one bulk-set ioctl). Registers and coils are planned into the fewest
// block writes, as on Modbus, so a simulated bus sees what a real one would.
#pragma once

#include <memory>
#include <vector>

#include "kr/firmware/player/output_sink.hpp"
#include "kr/hal/digital_output_bank.hpp"
#include "kr/hal/modbus/request_batching.hpp"
#include "kr/hal/register_bus.hpp"

namespace kr::player {

class direct_sink final : public output_sink {
public:
    /// Either may be null. `line_count` lines are written to `lines` (if any) every publish.
    /// `owned` keeps backend objects alive as long as the sink (and destroys them at release).
    direct_sink(hal::register_bus* bus, hal::digital_output_bank* lines, std::vector<std::shared_ptr<void>> owned = {});

private:
    void do_begin_frame() noexcept override;
    void do_set_register(std::uint8_t unit, std::uint16_t address, std::uint16_t word) noexcept override;
    void do_set_coil(std::uint8_t unit, std::uint16_t address, bool on) noexcept override;
    void do_set_line(std::size_t index, bool level) noexcept override;
    void do_publish() noexcept override;
    sink_counters do_counters() const noexcept override { return m_counters; }
    void do_release() noexcept override;

    hal::register_bus* m_bus;
    hal::digital_output_bank* m_lines;
    std::vector<std::shared_ptr<void>> m_owned;
    // Preallocated to the frame capacity once; the tick only fills them.
    std::vector<hal::modbus::register_value> m_registers;
    std::vector<hal::modbus::coil_value> m_coils;
    std::vector<hal::modbus::request> m_plan;
    std::vector<std::uint16_t> m_words;
    std::unique_ptr<bool[]> m_coil_bits;
    std::unique_ptr<bool[]> m_levels;
    std::size_t m_line_count = 0;
    bool m_lines_touched = false;
    bool m_frame_truncated = false;
    sink_counters m_counters;
};

} // namespace kr::player
