// The result of every HAL call. No exception crosses the HAL boundary: backends catch what
// their libraries throw and report it here.
#pragma once

#include <cstdint>

namespace kr::hal {

enum class status : std::uint8_t {
    ok,
    timeout,         ///< the device did not answer in time
    disconnected,    ///< the connection is gone (the backend reconnects on its own schedule)
    exception_reply, ///< the device answered with an error (e.g. Modbus illegal data address)
    busy,            ///< the resource is held by someone else (e.g. a GPIO line)
    invalid,         ///< a programming error: wrong frame size, unknown line
    io_error,        ///< any other failure of the operating system or library
};

[[nodiscard]] constexpr const char* to_string(status s) noexcept {
    switch (s) {
    case status::ok: return "ok";
    case status::timeout: return "timeout";
    case status::disconnected: return "disconnected";
    case status::exception_reply: return "exception reply";
    case status::busy: return "busy";
    case status::invalid: return "invalid";
    case status::io_error: return "I/O error";
    }
    return "?";
}

} // namespace kr::hal
