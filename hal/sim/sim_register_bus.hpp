// A simulated Modbus-like register bus: a set of slaves (units), each with 65536 holding
// registers and coils, that records every write with its virtual time. Scripted faults per unit
// (timeouts, disconnects, exception replies in time windows), unknown units time out, and
// address ranges can be declared illegal (they answer with an exception reply).
//
// It is also a register link (keyrig sim puts it under the real Modbus worker): it can be
// connected and disconnected, a `disconnected` fault drops the link (and refuses connects while
// it lasts), and each request takes virtual time — the request time, or the response timeout
// for one that times out — so that a slow slave costs frames in a simulation as it would on a
// real bus. busy_until() says when the bus is free again.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "kr/hal/monotonic_clock.hpp"
#include "kr/hal/register_link.hpp"
#include "kr/hal/sim/sim_faults.hpp"

namespace kr::hal::sim {

struct recorded_write {
    core::micros at = 0;
    std::uint8_t unit = 0;
    std::uint16_t address = 0;
    bool coils = false;
    std::vector<std::uint16_t> values; ///< registers, or coils as 0/1
};

class sim_register_bus final : public register_link {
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

    /// Each accepted write also goes to `observer` (e.g. a log file); with `keep` false it is
    /// not kept in writes(), so that a long run stays in bounded memory.
    void observe_writes(std::function<void(const recorded_write&)> observer, bool keep) {
        m_observer = std::move(observer);
        m_keep = keep;
    }
    /// Virtual time a request takes (its round trip), and what a timed-out one costs.
    void set_timing(core::micros request_time, core::micros timeout) noexcept {
        m_request_time = request_time;
        m_timeout = timeout;
    }
    /// Faults of the link itself: a `disconnected` window drops it and refuses connects.
    fault_script& link_faults() { return m_link_faults; }
    /// When the last request ends (virtual time); the worker should not start another before.
    [[nodiscard]] core::micros busy_until() const noexcept { return m_busy_until; }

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

    // The time this request starts (after the previous one), and the bus busy until it ends.
    core::micros begin_request(status outcome) noexcept {
        const core::micros start = std::max(m_clock.now(), m_busy_until);
        m_busy_until = start + (outcome == status::timeout ? m_timeout : m_request_time);
        return start;
    }

    status check(std::uint8_t unit, std::uint16_t address, std::size_t count, unit_state*& state) noexcept {
        if (!m_connected) {
            return status::disconnected;
        }
        const core::micros at = std::max(m_clock.now(), m_busy_until);
        if (m_link_faults.at(at) == status::disconnected) {
            m_connected = !m_as_link; // a link stays down until connected again
            return status::disconnected;
        }
        const auto it = m_units.find(unit);
        if (it == m_units.end()) {
            return status::timeout; // nobody answers for an unknown unit
        }
        state = &it->second;
        if (const status s = state->faults.at(at); s != status::ok) {
            if (s == status::disconnected) {
                m_connected = !m_as_link;
            }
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
        const status s = check(unit, address, values.size(), state);
        const core::micros at = begin_request(s);
        if (s != status::ok) {
            return s;
        }
        std::copy(values.begin(), values.end(), state->registers.begin() + address);
        record(at, unit, address, false, [&](std::vector<std::uint16_t>& v) { v.assign(values.begin(), values.end()); });
        return status::ok;
    }

    status do_write_coils(std::uint8_t unit, std::uint16_t address, std::span<const bool> values) noexcept override {
        unit_state* state = nullptr;
        const status s = check(unit, address, values.size(), state);
        const core::micros at = begin_request(s);
        if (s != status::ok) {
            return s;
        }
        for (std::size_t i = 0; i < values.size(); ++i) {
            state->coils[address + i] = values[i];
        }
        record(at, unit, address, true, [&](std::vector<std::uint16_t>& v) {
            for (const bool b : values) {
                v.push_back(b ? 1 : 0);
            }
        });
        return status::ok;
    }

    // The write, for whoever wants it: built in one reused record (whose values keep their
    // room), so a long simulation that keeps nothing allocates nothing per request.
    template <typename Fill>
    void record(core::micros at, std::uint8_t unit, std::uint16_t address, bool coils, Fill fill) {
        if (!m_observer && !m_keep) {
            return;
        }
        m_scratch.at = at;
        m_scratch.unit = unit;
        m_scratch.address = address;
        m_scratch.coils = coils;
        m_scratch.values.clear();
        fill(m_scratch.values);
        if (m_observer) {
            m_observer(m_scratch);
        }
        if (m_keep) {
            m_writes.push_back(m_scratch);
        }
    }

    status do_connect() noexcept override {
        if (m_link_faults.at(m_clock.now()) == status::disconnected) {
            return status::disconnected;
        }
        m_as_link = true;
        m_connected = true;
        return status::ok;
    }
    void do_disconnect() noexcept override { m_connected = false; }
    bool do_connected() const noexcept override { return m_connected; }

    const monotonic_clock& m_clock;
    std::map<std::uint8_t, unit_state> m_units;
    std::vector<recorded_write> m_writes;
    recorded_write m_scratch;
    std::function<void(const recorded_write&)> m_observer;
    bool m_keep = true;
    fault_script m_link_faults;
    bool m_connected = true; // a bus used directly (not as a link) is simply there
    bool m_as_link = false;  // connect() was called: a disconnect lasts until the next connect
    core::micros m_request_time = 0;
    core::micros m_timeout = 0;
    core::micros m_busy_until = 0;
};

} // namespace kr::hal::sim
