#include "kr/firmware/boards/linux/direct_sink.hpp"

namespace kr::player {

direct_sink::direct_sink(hal::register_bus* bus, hal::digital_output_bank* lines,
                         std::vector<std::shared_ptr<void>> owned)
    : m_bus(bus), m_lines(lines), m_owned(std::move(owned)), m_line_count(lines ? lines->line_count() : 0) {
    m_registers.reserve(hal::max_frame_registers);
    m_coils.reserve(hal::max_frame_coils);
    m_plan.reserve(hal::max_frame_registers + hal::max_frame_coils);
    m_words.reserve(hal::max_frame_registers);
    m_coil_bits = std::make_unique<bool[]>(hal::max_frame_coils);
    m_levels = std::make_unique<bool[]>(m_line_count + 1);
}

void direct_sink::do_begin_frame() noexcept {
    m_registers.clear();
    m_coils.clear();
    m_lines_touched = false;
}

void direct_sink::do_set_register(std::uint8_t unit, std::uint16_t address, std::uint16_t word) noexcept {
    if (m_registers.size() < hal::max_frame_registers) {
        m_registers.push_back({unit, address, word});
    } else {
        m_frame_truncated = true;
    }
}

void direct_sink::do_set_coil(std::uint8_t unit, std::uint16_t address, bool on) noexcept {
    if (m_coils.size() < hal::max_frame_coils) {
        m_coils.push_back({unit, address, on});
    } else {
        m_frame_truncated = true;
    }
}

void direct_sink::do_set_line(std::size_t index, bool level) noexcept {
    if (index < m_line_count) {
        m_levels[index] = level;
        m_lines_touched = true;
    }
}

void direct_sink::do_publish() noexcept {
    ++m_counters.published;
    m_counters.truncated += m_frame_truncated ? 1 : 0;
    m_frame_truncated = false;
    bool ok = true;
    if (m_bus != nullptr && !m_registers.empty()) {
        hal::modbus::plan_register_requests(m_registers, m_plan);
        for (const hal::modbus::request& r : m_plan) {
            m_words.clear();
            for (std::size_t i = 0; i < r.count; ++i) {
                m_words.push_back(m_registers[r.first + i].value);
            }
            ok = m_bus->write_registers(r.unit, r.address, m_words) == hal::status::ok && ok;
        }
    }
    if (m_bus != nullptr && !m_coils.empty()) {
        hal::modbus::plan_coil_requests(m_coils, m_plan);
        for (const hal::modbus::request& r : m_plan) {
            for (std::size_t i = 0; i < r.count; ++i) {
                m_coil_bits[i] = m_coils[r.first + i].value;
            }
            ok = m_bus->write_coils(r.unit, r.address, {m_coil_bits.get(), r.count}) == hal::status::ok && ok;
        }
    }
    if (m_lines != nullptr && m_lines_touched) {
        ok = m_lines->write({m_levels.get(), m_line_count}) == hal::status::ok && ok;
    }
    if (ok) {
        ++m_counters.written;
    } else {
        ++m_counters.dropped;
        ++m_counters.errors;
    }
}

void direct_sink::do_release() noexcept {
    m_bus = nullptr;
    m_lines = nullptr;
    m_owned.clear(); // a gpiod bank releases its lines when destroyed
}

} // namespace kr::player
