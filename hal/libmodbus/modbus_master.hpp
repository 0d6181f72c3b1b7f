// A Modbus master (TCP or RTU) over libmodbus, as a register_bus. Every call blocks for at most
// the response timeout, so the player calls it only from its I/O worker (modbus_output), never
// from the tick.
//
// Design choices, from libmodbus's behaviour (../shared/recipes/modbus-peers.md):
//   - the response timeout is always set explicitly (libmodbus's default is 500 ms);
//   - error recovery stays NONE: with LINK recovery a write blocks for a whole outage;
//     reconnecting is the caller's decision (modbus_output does it with back-off);
//   - after a timeout the link is resynchronised before the next request: a reply arriving late
//     would otherwise be taken as the answer to that request (and, off by one transaction, to
//     every later one). TCP reconnects (the only way to be sure nothing late is still on its
//     way); RTU flushes the line;
//   - a broken connection is closed at once, so the next call reports `disconnected` without
//     touching the socket.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "kr/hal/register_link.hpp"

struct _modbus; // libmodbus's context; kept out of this header

namespace kr::hal::modbus {

struct link_settings {
    enum class kind : std::uint8_t { tcp, rtu };
    kind type = kind::tcp;
    // TCP
    std::string host = "127.0.0.1";
    int port = 502;
    // RTU
    std::string device;
    int baud = 115200;
    char parity = 'N';
    int data_bits = 8;
    int stop_bits = 1;
    /// RTU: the least silence kept between the end of a reply (or of a failed exchange) and the
    /// next request — the spec's inter-frame delay, 3.5 characters (1.75 ms above 19200 baud),
    /// for slaves that insist on it. 0: the next request leaves as soon as it is ready, as
    /// libmodbus does (docs/rig-format.md).
    std::chrono::microseconds frame_gap{0};
    /// How long a request may wait for its reply.
    std::chrono::microseconds response_timeout{50'000};
};

/// What the last failed call said (for logs and status lines).
struct last_error {
    status result = status::ok;
    std::string message;
};

class modbus_master final : public register_link {
public:
    explicit modbus_master(link_settings settings);
    ~modbus_master() override;
    modbus_master(const modbus_master&) = delete;
    modbus_master& operator=(const modbus_master&) = delete;

    // connect() blocks up to the connect timeout; returns ok, or disconnected / io_error.

    /// For tests (the reply fuzzer): takes `fd`, already open (one end of a socketpair), as the
    /// link instead of opening the host or the device; framing, timeouts and the handling of
    /// replies are those of the link type. The master closes it. A later reconnect opens the
    /// host or device as usual.
    [[nodiscard]] status adopt_descriptor(int fd) noexcept;
    [[nodiscard]] const last_error& error() const noexcept { return m_error; }
    [[nodiscard]] const link_settings& settings() const noexcept { return m_settings; }

private:
    status do_connect() noexcept override;
    void do_disconnect() noexcept override;
    bool do_connected() const noexcept override { return m_connected; }
    status do_write_registers(std::uint8_t unit, std::uint16_t address,
                              std::span<const std::uint16_t> values) noexcept override;
    status do_write_coils(std::uint8_t unit, std::uint16_t address, std::span<const bool> values) noexcept override;
    status open_link(int adopted_fd) noexcept; ///< adopted_fd < 0: open the host or device
    status fail(int err) noexcept;
    status resynchronise() noexcept;
    /// RTU: waits until the line has been quiet for frame_gap since the last exchange ended.
    void keep_frame_gap() noexcept;

    link_settings m_settings;
    std::chrono::steady_clock::time_point m_line_quiet_since{};
    _modbus* m_ctx = nullptr;
    bool m_connected = false;
    bool m_resync = false; ///< a reply may still be on its way: resynchronise before the next request
    last_error m_error;
};

} // namespace kr::hal::modbus
