// A register bus reached over a link that can go down: a Modbus TCP connection or an RTU line.
// The owner decides when to (re)connect; writes on a link that is down report `disconnected`
// without touching the wire. Implemented by the libmodbus master (hal/libmodbus/modbus_master.hpp)
// and by the simulated slave (hal/sim/sim_register_bus.hpp), so that the same I/O worker
// (hal/modbus/modbus_output.hpp) drives either.
#pragma once

#include "kr/hal/register_bus.hpp"
#include "kr/hal/status.hpp"

namespace kr::hal {

class register_link : public register_bus {
public:
    /// Opens the link. May block (a TCP connect); returns ok, or disconnected / io_error.
    [[nodiscard]] status connect() noexcept { return do_connect(); }
    void disconnect() noexcept { do_disconnect(); }
    [[nodiscard]] bool connected() const noexcept { return do_connected(); }

private:
    virtual status do_connect() noexcept = 0;
    virtual void do_disconnect() noexcept = 0;
    virtual bool do_connected() const noexcept = 0;
};

} // namespace kr::hal
