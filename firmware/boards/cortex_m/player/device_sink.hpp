// One rig device on the bare-metal board, as the player's output_sink interface sees it: the
// holding registers and coils each tick's frame sets (for a Modbus device, the words an RTU
// master on this board puts on the wire — this image has no UART driver yet, so the image of
// the registers is what it would send, and what the test compares) and its GPIO lines, written
// to the board's pins (board.hpp) when the frame is published and read back from them.
//
// Fixed-size, allocates nothing; a frame with more values than it holds is counted as
// truncated, as the PC's sinks count it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kr/firmware/boards/cortex_m/player/board.hpp"
#include "kr/firmware/player/output_sink.hpp"

namespace kr::baremetal {

class device_sink final : public player::output_sink {
public:
    static constexpr std::size_t register_capacity = 32;
    static constexpr std::size_t line_capacity = 32;

    /// Line `index` of this device is the board's line (pin) `offset`.
    void add_line(std::size_t index, unsigned offset) noexcept {
        if (index < line_capacity) {
            m_offsets[index] = offset;
            m_lines = index + 1 > m_lines ? index + 1 : m_lines;
            if (board::has_pin(offset)) {
                board::pin_output(offset);
            }
        }
    }

    /// The word the device holds at (unit, address); false if no frame has set it.
    bool word(std::uint8_t unit, std::uint16_t address, std::uint16_t& out) const noexcept {
        const slot* s = find(unit, address, false);
        if (s != nullptr) {
            out = s->value;
        }
        return s != nullptr;
    }
    /// The level of line `index`: read back from its pin where the board has one.
    [[nodiscard]] bool level(std::size_t index) const noexcept {
        if (index >= m_lines) {
            return false;
        }
        return board::has_pin(m_offsets[index]) ? board::pin_read_back(m_offsets[index]) : m_levels[index];
    }

private:
    struct slot {
        std::uint8_t unit = 0;
        bool coil = false;
        std::uint16_t address = 0;
        std::uint16_t value = 0;
    };

    const slot* find(std::uint8_t unit, std::uint16_t address, bool coil) const noexcept {
        for (std::size_t i = 0; i < m_used; ++i) {
            if (m_slots[i].unit == unit && m_slots[i].address == address && m_slots[i].coil == coil) {
                return &m_slots[i];
            }
        }
        return nullptr;
    }
    // Every frame sets the same values in the same order: the slot after the last one set is
    // tried first, so a frame costs one comparison a value rather than a search (the search
    // remains for a value out of that order, or new).
    void put(std::uint8_t unit, std::uint16_t address, bool coil, std::uint16_t value) noexcept {
        slot* next = m_next < m_used ? &m_slots[m_next] : nullptr;
        if (next == nullptr || next->unit != unit || next->address != address || next->coil != coil) {
            const slot* s = find(unit, address, coil);
            next = s != nullptr ? &m_slots[s - m_slots] : nullptr;
        }
        if (next != nullptr) {
            next->value = value;
            m_next = static_cast<std::size_t>(next - m_slots) + 1;
        } else if (m_used < register_capacity) {
            m_slots[m_used++] = {unit, coil, address, value};
            m_next = m_used;
        } else {
            m_frame_truncated = true;
        }
    }

    void do_begin_frame() noexcept override {
        m_frame_truncated = false;
        m_next = 0;
    }
    void do_set_register(std::uint8_t unit, std::uint16_t address, std::uint16_t word) noexcept override {
        put(unit, address, false, word);
    }
    void do_set_coil(std::uint8_t unit, std::uint16_t address, bool on) noexcept override {
        put(unit, address, true, on ? 1 : 0);
    }
    void do_set_line(std::size_t index, bool level) noexcept override {
        if (index < m_lines) {
            m_levels[index] = level;
        } else {
            m_frame_truncated = true;
        }
    }
    void do_publish() noexcept override {
        for (std::size_t i = 0; i < m_lines; ++i) {
            if (board::has_pin(m_offsets[i])) {
                board::pin_write(m_offsets[i], m_levels[i]);
            }
        }
        ++m_counters.published;
        ++m_counters.written; // the registers and pins are the device: nothing is lost on the way
        m_counters.truncated += m_frame_truncated ? 1 : 0;
    }
    player::sink_counters do_counters() const noexcept override { return m_counters; }
    void do_release() noexcept override {}

    slot m_slots[register_capacity]{};
    std::size_t m_used = 0;
    std::size_t m_next = 0; ///< the slot the frame's next value most likely goes to
    unsigned m_offsets[line_capacity]{};
    bool m_levels[line_capacity]{};
    std::size_t m_lines = 0;
    bool m_frame_truncated = false;
    player::sink_counters m_counters{};
};

} // namespace kr::baremetal
