// A register bus (Modbus holding registers and coils): block writes addressed by unit (slave
// id) and start address. Whether a call blocks is the backend's contract; the player only
// calls a blocking bus from its I/O worker, never from the tick.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "kr/hal/status.hpp"

namespace kr::hal {

/// What one device's frame (one tick's values) holds at most: the sinks preallocate this much,
/// and the rig loader refuses a device with more registers or coils than that.
inline constexpr std::size_t max_frame_registers = 1024;
inline constexpr std::size_t max_frame_coils = 1024;

class register_bus {
public:
    virtual ~register_bus() = default;

    /// Writes consecutive holding registers starting at `address`.
    [[nodiscard]] status write_registers(std::uint8_t unit, std::uint16_t address,
                                         std::span<const std::uint16_t> values) noexcept {
        if (values.empty() || address + values.size() > 65536u) {
            return status::invalid;
        }
        return do_write_registers(unit, address, values);
    }

    /// Writes consecutive coils starting at `address`.
    [[nodiscard]] status write_coils(std::uint8_t unit, std::uint16_t address, std::span<const bool> values) noexcept {
        if (values.empty() || address + values.size() > 65536u) {
            return status::invalid;
        }
        return do_write_coils(unit, address, values);
    }

private:
    virtual status do_write_registers(std::uint8_t unit, std::uint16_t address,
                                      std::span<const std::uint16_t> values) noexcept = 0;
    virtual status do_write_coils(std::uint8_t unit, std::uint16_t address, std::span<const bool> values) noexcept = 0;
};

} // namespace kr::hal
