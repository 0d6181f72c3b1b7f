#include "kr/hal/i2c/i2c_dev.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace kr::hal::i2c {
namespace {

int smbus(int fd, std::uint8_t read_write, std::uint8_t command, std::uint32_t size, i2c_smbus_data* data) noexcept {
    i2c_smbus_ioctl_data args{};
    args.read_write = read_write;
    args.command = command;
    args.size = size;
    args.data = data;
    int rc = 0;
    do {
        rc = ioctl(fd, I2C_SMBUS, &args);
    } while (rc < 0 && errno == EINTR);
    return rc;
}

/// What an errno from a transfer means: no answer (the chip is gone or not there) is a
/// timeout-like loss, as a Modbus slave that does not answer.
status from_errno(int e) noexcept {
    switch (e) {
    case ENXIO:
    case EREMOTEIO:
    case ETIMEDOUT:
    case EAGAIN: return status::timeout;
    default: return status::io_error;
    }
}

} // namespace

std::variant<std::unique_ptr<i2c_dev>, std::string> i2c_dev::open(const std::string& bus, int address) {
    const int fd = ::open(bus.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
        const int e = errno;
        std::string why = "cannot open the I2C bus " + bus + ": " + std::strerror(e);
        if (e == ENOENT) {
            why += " (is I2C enabled — Raspberry Pi: dtparam=i2c_arm=on — and the i2c-dev module loaded?)";
        } else if (e == EACCES) {
            why += " (add the user to the i2c group)";
        }
        return why;
    }
    unsigned long funcs = 0;
    if (ioctl(fd, I2C_FUNCS, &funcs) < 0) {
        const std::string why = bus + " is not an I2C bus (I2C_FUNCS: " + std::strerror(errno) + ")";
        ::close(fd);
        return why;
    }
    if ((funcs & I2C_FUNC_SMBUS_WRITE_BYTE_DATA) == 0 || (funcs & I2C_FUNC_SMBUS_READ_BYTE_DATA) == 0) {
        ::close(fd);
        return "the adapter of " + bus + " cannot do SMBus byte-data transfers, which a PCA9685 needs";
    }
    if (ioctl(fd, I2C_SLAVE, static_cast<unsigned long>(address)) < 0) {
        const int e = errno;
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", address);
        std::string why = "cannot address " + std::string(hex) + " on " + bus + ": " + std::strerror(e);
        if (e == EBUSY) {
            why += " (a kernel driver holds it: remove the pca9685 overlay, or unbind pca9685-pwm)";
        }
        ::close(fd);
        return why;
    }
    const bool block = (funcs & I2C_FUNC_SMBUS_WRITE_I2C_BLOCK) != 0;
    return std::unique_ptr<i2c_dev>(new i2c_dev(fd, block));
}

i2c_dev::~i2c_dev() {
    if (m_fd >= 0) {
        ::close(m_fd);
    }
}

status i2c_dev::do_write_byte(std::uint8_t reg, std::uint8_t value) noexcept {
    i2c_smbus_data data{};
    data.byte = value;
    return smbus(m_fd, I2C_SMBUS_WRITE, reg, I2C_SMBUS_BYTE_DATA, &data) < 0 ? from_errno(errno) : status::ok;
}

status i2c_dev::do_read_byte(std::uint8_t reg, std::uint8_t& value) noexcept {
    i2c_smbus_data data{};
    if (smbus(m_fd, I2C_SMBUS_READ, reg, I2C_SMBUS_BYTE_DATA, &data) < 0) {
        return from_errno(errno);
    }
    value = data.byte;
    return status::ok;
}

status i2c_dev::do_write_block(std::uint8_t reg, std::span<const std::uint8_t> bytes) noexcept {
    i2c_smbus_data data{};
    data.block[0] = static_cast<std::uint8_t>(bytes.size()); // I2C block data: the length, then the bytes
    std::memcpy(&data.block[1], bytes.data(), bytes.size());
    return smbus(m_fd, I2C_SMBUS_WRITE, reg, I2C_SMBUS_I2C_BLOCK_DATA, &data) < 0 ? from_errno(errno) : status::ok;
}

} // namespace kr::hal::i2c
