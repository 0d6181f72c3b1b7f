// One device as the player's tick sees it: each tick the player fills a frame (every register,
// coil and line value the device should show) and publishes it. A sink never blocks the tick:
// Modbus sinks hand the frame to their I/O worker, GPIO and simulated sinks write at once
// (a GPIO bulk set is one non-blocking ioctl).
//
// Counters say what became of the frames; the player watches them to notice a lost device.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kr/core/time.hpp"

namespace kr::player {

struct sink_counters {
    std::uint64_t published = 0; ///< frames handed over by the tick
    std::uint64_t written = 0;   ///< frames that reached the device
    std::uint64_t dropped = 0;   ///< frames that did not (replaced by a newer one, or failed)
    std::uint64_t errors = 0;    ///< failed writes (timeouts, exception replies, disconnects, I/O)
    std::uint64_t truncated = 0; ///< frames with more values than the sink holds (the rest left out)
};

class output_sink {
public:
    virtual ~output_sink() = default;

    /// Starts this tick's frame (forgets the previous tick's values).
    void begin_frame() noexcept { do_begin_frame(); }
    /// A holding register (one 16-bit word) on `unit`.
    void set_register(std::uint8_t unit, std::uint16_t address, std::uint16_t word) noexcept {
        do_set_register(unit, address, word);
    }
    void set_coil(std::uint8_t unit, std::uint16_t address, bool on) noexcept { do_set_coil(unit, address, on); }
    /// A GPIO line, by its index in the sink's line list (the order the player opened them in).
    void set_line(std::size_t index, bool level) noexcept { do_set_line(index, level); }
    /// Hands the frame over. Never blocks on the device.
    void publish() noexcept { do_publish(); }

    [[nodiscard]] sink_counters counters() const noexcept { return do_counters(); }

    /// Lets go of the hardware: GPIO lines released, Modbus connections closed. Not for the tick.
    void release() noexcept { do_release(); }

private:
    virtual void do_begin_frame() noexcept = 0;
    virtual void do_set_register(std::uint8_t unit, std::uint16_t address, std::uint16_t word) noexcept = 0;
    virtual void do_set_coil(std::uint8_t unit, std::uint16_t address, bool on) noexcept = 0;
    virtual void do_set_line(std::size_t index, bool level) noexcept = 0;
    virtual void do_publish() noexcept = 0;
    virtual sink_counters do_counters() const noexcept = 0;
    virtual void do_release() noexcept = 0;
};

} // namespace kr::player
