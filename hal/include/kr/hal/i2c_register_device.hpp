// A chip on an I2C bus seen as byte registers, through SMBus transfers — byte data, and "I2C
// block" writes of up to 32 consecutive registers — which every Linux adapter that can talk to
// a register chip offers, even those without plain I2C messages (the kernel's i2c-stub; some
// SoC controllers). Each call is one transfer and blocks for as long as the bus takes: only an
// I/O worker calls it, never the tick.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "kr/hal/status.hpp"

namespace kr::hal {

class i2c_register_device {
public:
    static constexpr std::size_t max_block = 32; ///< bytes in one I2C block transfer (SMBus's limit)

    virtual ~i2c_register_device() = default;

    [[nodiscard]] status write_byte(std::uint8_t reg, std::uint8_t value) noexcept { return do_write_byte(reg, value); }
    [[nodiscard]] status read_byte(std::uint8_t reg, std::uint8_t& value) noexcept { return do_read_byte(reg, value); }
    /// `bytes` into registers reg, reg + 1, … (the chip's auto-increment) in one transfer; at most
    /// max_block bytes, and only when block_writes() (else status::invalid).
    [[nodiscard]] status write_block(std::uint8_t reg, std::span<const std::uint8_t> bytes) noexcept {
        if (bytes.empty() || bytes.size() > max_block || !block_writes()) {
            return status::invalid;
        }
        return do_write_block(reg, bytes);
    }
    /// Whether the adapter does I2C block writes (else the caller writes byte by byte).
    [[nodiscard]] bool block_writes() const noexcept { return do_block_writes(); }

private:
    virtual status do_write_byte(std::uint8_t reg, std::uint8_t value) noexcept = 0;
    virtual status do_read_byte(std::uint8_t reg, std::uint8_t& value) noexcept = 0;
    virtual status do_write_block(std::uint8_t reg, std::span<const std::uint8_t> bytes) noexcept = 0;
    virtual bool do_block_writes() const noexcept = 0;
};

} // namespace kr::hal
