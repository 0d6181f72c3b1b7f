// A simulated Modbus-like register bus: a set of slaves (units), each with 65536 holding
// registers and coils, that records every write with its virtual time. Scripted faults per unit
// (timeouts, disconnects, exception replies in time windows), unknown units time out, and
// address ranges can be declared illegal (they answer with an exception reply).
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "kr/hal/monotonic_clock.hpp"
#include "kr/hal/register_bus.hpp"
#include "kr/hal/sim/sim_faults.hpp"

namespace kr::hal::sim {

struct recorded_write {
    core::micros at = 0;
    std::uint8_t unit = 0;
    std::uint16_t address = 0;
    bool coils = false;
    std::vector<std::uint16_t> values; ///< registers, or coils as 0/1
};

class sim_register_bus final : public register_bus {
public:
    explicit sim_register_bus(const monotonic_clock& time) : m_clock(time) {}

    /// Adds slave `unit`; only added units answer.
    void add_unit(std::uint8_t unit) { m_units[unit]; }
    /// Writes touching [first, last] on `unit` get an exception reply (illegal data address).
    void make_illegal(std::uint8_t unit, std::uint16_t first, std::uint16_t last) {
        m_units.at(unit).illegal.push_back({first, last});
    }
    fault_script& faults(std::uint8_t unit) { return m_units.at(unit).faults; }

    [[nodiscard]] std::uint16_t holding_register(std::uint8_t unit, std::uint16_t address) const {
        return m_units.at(unit).registers[address];
    }
    [[nodiscard]] bool coil(std::uint8_t unit, std::uint16_t address) const { return m_units.at(unit).coils[address]; }
    [[nodiscard]] const std::vector<recorded_write>& writes() const noexcept { return m_writes; }

private:
    struct range {
        std::uint16_t first, last;
    };
    struct unit_state {
        std::vector<std::uint16_t> registers = std::vector<std::uint16_t>(65536, 0);
        std::vector<bool> coils = std::vector<bool>(65536, false);
        std::vector<range> illegal;
        fault_script faults;
    };

    status check(std::uint8_t unit, std::uint16_t address, std::size_t count, unit_state*& state) noexcept {
        const auto it = m_units.find(unit);
        if (it == m_units.end()) {
            return status::timeout; // nobody answers for an unknown unit
        }
        state = &it->second;
        if (const status s = state->faults.at(m_clock.now()); s != status::ok) {
            return s;
        }
        const std::size_t end = address + count - 1;
        for (const range& r : state->illegal) {
            if (address <= r.last && end >= r.first) {
                return status::exception_reply;
            }
        }
        return status::ok;
    }

    status do_write_registers(std::uint8_t unit, std::uint16_t address,
                              std::span<const std::uint16_t> values) noexcept override {
        unit_state* state = nullptr;
        if (const status s = check(unit, address, values.size(), state); s != status::ok) {
            return s;
        }
        std::copy(values.begin(), values.end(), state->registers.begin() + address);
        m_writes.push_back({m_clock.now(), unit, address, false, {values.begin(), values.end()}});
        return status::ok;
    }

    status do_write_coils(std::uint8_t unit, std::uint16_t address, std::span<const bool> values) noexcept override {
        unit_state* state = nullptr;
        if (const status s = check(unit, address, values.size(), state); s != status::ok) {
            return s;
        }
        recorded_write w{m_clock.now(), unit, address, true, {}};
        for (std::size_t i = 0; i < values.size(); ++i) {
            state->coils[address + i] = values[i];
            w.values.push_back(values[i] ? 1 : 0);
        }
        m_writes.push_back(std::move(w));
        return status::ok;
    }

    const monotonic_clock& m_clock;
    std::map<std::uint8_t, unit_state> m_units;
    std::vector<recorded_write> m_writes;
};

} // namespace kr::hal::sim
