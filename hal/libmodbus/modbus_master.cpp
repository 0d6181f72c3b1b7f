#include "kr/hal/libmodbus/modbus_master.hpp"

#include <modbus.h>

#include <unistd.h>

#include <cerrno>
#include <thread>
#include <vector>

namespace kr::hal::modbus {

modbus_master::modbus_master(link_settings settings) : m_settings(std::move(settings)) {}

modbus_master::~modbus_master() { disconnect(); }

void modbus_master::do_disconnect() noexcept {
    if (m_ctx != nullptr) {
        modbus_close(m_ctx);
        modbus_free(m_ctx);
        m_ctx = nullptr;
    }
    m_connected = false;
}

status modbus_master::do_connect() noexcept { return open_link(-1); }

status modbus_master::adopt_descriptor(int fd) noexcept { return open_link(fd); }

status modbus_master::open_link(int adopted_fd) noexcept {
    do_disconnect();
    if (m_settings.type == link_settings::kind::tcp) {
        // The protocol-independent context: the host may be a name (resolved with getaddrinfo
        // at each connect, on the I/O worker) or an IPv4 or IPv6 address.
        m_ctx = modbus_new_tcp_pi(m_settings.host.c_str(), std::to_string(m_settings.port).c_str());
    } else {
        m_ctx = modbus_new_rtu(m_settings.device.c_str(), m_settings.baud, m_settings.parity, m_settings.data_bits,
                               m_settings.stop_bits);
    }
    if (m_ctx == nullptr) {
        if (adopted_fd >= 0) {
            ::close(adopted_fd);
        }
        m_error = {status::io_error, "cannot create the libmodbus context: " + std::string(modbus_strerror(errno))};
        return status::io_error;
    }
    const auto us = m_settings.response_timeout.count();
    modbus_set_response_timeout(m_ctx, static_cast<std::uint32_t>(us / 1'000'000),
                                static_cast<std::uint32_t>(us % 1'000'000));
    modbus_set_error_recovery(m_ctx, MODBUS_ERROR_RECOVERY_NONE);
    if (adopted_fd >= 0) {
        modbus_set_socket(m_ctx, adopted_fd);
    } else if (modbus_connect(m_ctx) != 0) {
        m_error = {status::disconnected, "cannot connect: " + std::string(modbus_strerror(errno))};
        modbus_free(m_ctx);
        m_ctx = nullptr;
        return status::disconnected;
    }
    m_connected = true;
    m_error = {};
    return status::ok;
}

status modbus_master::fail(int err) noexcept {
    status s = status::io_error;
    if (err == ETIMEDOUT) {
        s = status::timeout;
        m_resync = true; // its reply may still come: see resynchronise()
    } else if (err > MODBUS_ENOBASE && err < MODBUS_ENOBASE + MODBUS_EXCEPTION_MAX) {
        s = status::exception_reply;
    } else if (err == ECONNRESET || err == EPIPE || err == EBADF || err == ECONNREFUSED || err == ENOTCONN ||
               err == ECONNABORTED) {
        s = status::disconnected;
    } else if (err == EMBBADDATA || err == EMBBADCRC || err == EMBBADSLAVE) {
        m_resync = true; // out of step with the peer (a reply to an earlier request)
    }
    m_error = {s, modbus_strerror(err)};
    if (s == status::disconnected) {
        disconnect();
    }
    return s;
}

status modbus_master::resynchronise() noexcept {
    m_resync = false;
    if (m_settings.type == link_settings::kind::tcp) {
        return connect(); // a fresh connection carries no late reply
    }
    modbus_flush(m_ctx);
    return status::ok;
}

void modbus_master::keep_frame_gap() noexcept {
    // On the I/O worker's thread, never the tick's: sleeping here delays only the bus.
    if (m_settings.type == link_settings::kind::rtu && m_settings.frame_gap.count() > 0) {
        std::this_thread::sleep_until(m_line_quiet_since + m_settings.frame_gap);
    }
}

status modbus_master::do_write_registers(std::uint8_t unit, std::uint16_t address,
                                         std::span<const std::uint16_t> values) noexcept {
    if (!m_connected) {
        return status::disconnected;
    }
    if (m_resync && resynchronise() != status::ok) {
        return status::disconnected;
    }
    modbus_set_slave(m_ctx, unit);
    // Always FC16, one register or many: one function code for devices to support.
    const int n = static_cast<int>(values.size());
    keep_frame_gap();
    const int rc = modbus_write_registers(m_ctx, address, n, values.data());
    m_line_quiet_since = std::chrono::steady_clock::now();
    return rc == n ? status::ok : fail(errno);
}

status modbus_master::do_write_coils(std::uint8_t unit, std::uint16_t address, std::span<const bool> values) noexcept {
    if (!m_connected) {
        return status::disconnected;
    }
    if (m_resync && resynchronise() != status::ok) {
        return status::disconnected;
    }
    modbus_set_slave(m_ctx, unit);
    // libmodbus takes one byte per coil.
    std::uint8_t bits[2000];
    const std::size_t n = values.size() < sizeof bits ? values.size() : sizeof bits;
    for (std::size_t i = 0; i < n; ++i) {
        bits[i] = values[i] ? 1 : 0;
    }
    keep_frame_gap();
    const int rc = modbus_write_bits(m_ctx, address, static_cast<int>(n), bits);
    m_line_quiet_since = std::chrono::steady_clock::now();
    return rc == static_cast<int>(n) ? status::ok : fail(errno);
}

} // namespace kr::hal::modbus
