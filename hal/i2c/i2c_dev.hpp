// A chip on a Linux I2C bus through i2c-dev (/dev/i2c-N): the I2C_SMBUS ioctl for byte data
// and I2C block data transfers, the adapter's abilities from I2C_FUNCS. No library: the
// kernel's own interface (linux/i2c-dev.h). Needs the i2c-dev module (Raspberry Pi OS:
// dtparam=i2c_arm=on) and a user in the i2c group.
#pragma once

#include <memory>
#include <string>
#include <variant>

#include "kr/hal/i2c_register_device.hpp"

namespace kr::hal::i2c {

class i2c_dev final : public i2c_register_device {
public:
    /// Opens `bus` (e.g. /dev/i2c-1) for the chip at 7-bit `address`; the reason in words when
    /// it cannot (no such bus, no permission, a kernel driver holds the address, an adapter
    /// without byte transfers). Nothing is sent yet.
    static std::variant<std::unique_ptr<i2c_dev>, std::string> open(const std::string& bus, int address);
    ~i2c_dev() override;
    i2c_dev(const i2c_dev&) = delete;
    i2c_dev& operator=(const i2c_dev&) = delete;

private:
    i2c_dev(int fd, bool block) noexcept : m_fd(fd), m_block(block) {}
    status do_write_byte(std::uint8_t reg, std::uint8_t value) noexcept override;
    status do_read_byte(std::uint8_t reg, std::uint8_t& value) noexcept override;
    status do_write_block(std::uint8_t reg, std::span<const std::uint8_t> bytes) noexcept override;
    bool do_block_writes() const noexcept override { return m_block; }

    int m_fd;
    bool m_block;
};

} // namespace kr::hal::i2c
