// One Modbus device as the player's tick sees it: the tick fills a frame (every register and
// coil value of this tick) and publishes it, never waiting; an I/O worker thread takes the
// newest frame, plans it into the fewest FC16/FC15 requests and writes them through a
// modbus_master, reconnecting with back-off when the link is gone.
//
// Accounting: every published frame ends up in exactly one counter — written, or dropped with
// its reason (replaced by a newer frame before it went out, timeout, exception reply,
// disconnected, other I/O error, or still pending at stop). After a reconnect the newest frame
// goes out first; older ones are never replayed.
#pragma once

#include <atomic>
#include <cstdint>
#include <semaphore>
#include <thread>
#include <vector>

#include "kr/hal/newest_frame_mailbox.hpp"
#include "kr/hal/modbus/modbus_master.hpp"
#include "kr/hal/modbus/request_batching.hpp"

namespace kr::hal::modbus {

/// One tick's values for one device. Fixed capacity: filling it never allocates.
struct output_frame {
    static constexpr std::size_t max_registers = 1024;
    static constexpr std::size_t max_coils = 1024;
    std::size_t register_count = 0;
    register_value registers[max_registers];
    std::size_t coil_count = 0;
    coil_value coils[max_coils];

    void clear() noexcept { register_count = coil_count = 0; }
    /// Returns false (and stores nothing) when the frame is full.
    bool add_register(std::uint8_t unit, std::uint16_t address, std::uint16_t value) noexcept {
        if (register_count == max_registers) {
            return false;
        }
        registers[register_count++] = {unit, address, value};
        return true;
    }
    bool add_coil(std::uint8_t unit, std::uint16_t address, bool value) noexcept {
        if (coil_count == max_coils) {
            return false;
        }
        coils[coil_count++] = {unit, address, value};
        return true;
    }
};

struct output_counters {
    std::uint64_t published = 0;
    std::uint64_t written = 0;
    std::uint64_t dropped_replaced = 0;
    std::uint64_t dropped_timeout = 0;
    std::uint64_t dropped_exception = 0;
    std::uint64_t dropped_disconnected = 0;
    std::uint64_t dropped_io_error = 0;
    std::uint64_t dropped_at_stop = 0;
    std::uint64_t requests = 0;   ///< FC16/FC15 requests sent successfully
    std::uint64_t reconnects = 0; ///< successful connects after the first
    [[nodiscard]] std::uint64_t dropped() const noexcept {
        return dropped_replaced + dropped_timeout + dropped_exception + dropped_disconnected + dropped_io_error +
               dropped_at_stop;
    }
};

struct backoff_settings {
    std::chrono::milliseconds first{20};
    std::chrono::milliseconds max{1000};
};

class modbus_output {
public:
    modbus_output(link_settings link, backoff_settings backoff = {});
    ~modbus_output();
    modbus_output(const modbus_output&) = delete;
    modbus_output& operator=(const modbus_output&) = delete;

    /// Starts the worker (which connects in the background). Not for the tick: it may allocate.
    void start();
    /// Stops the worker and closes the link; a frame not yet written counts as dropped_at_stop.
    void stop();

    /// The tick's frame to fill. Wait-free, allocation-free.
    [[nodiscard]] output_frame& frame() noexcept { return m_mailbox.back(); }
    /// Hands the filled frame to the worker. Wait-free: never blocks on the device.
    void publish() noexcept;

    /// A snapshot of the counters (any thread).
    [[nodiscard]] output_counters counters() const noexcept;
    [[nodiscard]] bool link_up() const noexcept { return m_link_up.load(std::memory_order_relaxed); }

private:
    void run();
    bool write_frame(const output_frame& f);

    modbus_master m_master;
    backoff_settings m_backoff;
    newest_frame_mailbox<output_frame> m_mailbox;
    std::binary_semaphore m_wake{0};
    std::atomic<bool> m_running{false};
    std::atomic<bool> m_link_up{false};
    std::thread m_worker;

    // Counters written by one side each, read by anyone.
    std::atomic<std::uint64_t> m_published{0};
    std::atomic<std::uint64_t> m_written{0}, m_timeout{0}, m_exception{0}, m_disconnected{0}, m_io_error{0},
        m_at_stop{0}, m_requests{0}, m_reconnects{0};

    // Worker-only scratch, reused every frame (allocated once, at start).
    std::vector<register_value> m_registers;
    std::vector<coil_value> m_coils;
    std::vector<bool> m_coil_bits;
    std::vector<std::uint16_t> m_words;
    std::vector<request> m_plan;
};

} // namespace kr::hal::modbus
