// One Modbus device as the player's tick sees it: the tick fills a frame (every register and
// coil value of this tick) and publishes it, never waiting; an I/O worker takes the newest
// frame, plans it into the fewest FC16/FC15 requests and writes them through a register link,
// reconnecting with back-off when the link is gone.
//
// The worker is one step function (service()) run two ways: on its own thread against the
// libmodbus master (keyrig play: start()/stop()), or called by keyrig sim after each tick
// against a simulated slave in virtual time. Either way the tick's side, the mailbox, the
// request planning and the accounting are this same code; only the link differs. No libmodbus
// here: the master is hal/libmodbus/modbus_master.hpp.
//
// Accounting: every published frame ends up in exactly one counter — written, or dropped with
// its reason (replaced by a newer frame before it went out, timeout, exception reply,
// disconnected, other I/O error, or still pending at stop). After a reconnect the newest frame
// goes out first; older ones are never replayed.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "kr/hal/io_worker.hpp"
#include "kr/hal/modbus/request_batching.hpp"
#include "kr/hal/monotonic_clock.hpp"
#include "kr/hal/newest_frame_mailbox.hpp"
#include "kr/hal/register_link.hpp"

namespace kr::hal::modbus {

/// One tick's values for one device. Fixed capacity: filling it never allocates.
struct output_frame {
    static constexpr std::size_t max_registers = max_frame_registers;
    static constexpr std::size_t max_coils = max_frame_coils;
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
    /// `link` must outlive the output; `clock` times the reconnect back-off.
    modbus_output(register_link& link, const monotonic_clock& clock, backoff_settings backoff = {});
    ~modbus_output();
    modbus_output(const modbus_output&) = delete;
    modbus_output& operator=(const modbus_output&) = delete;

    /// Starts the worker thread (which connects in the background). Not for the tick: it may
    /// allocate. Without start(), the owner calls service() itself (keyrig sim).
    void start();
    /// Stops the worker (if started) and closes the link; a frame not yet written counts as
    /// dropped_at_stop.
    void stop();

    /// One step of the worker: connects when the back-off allows, takes the newest frame and
    /// writes it (blocking for as long as the link's writes do). Returns false when there was
    /// nothing to do. Only one thread may call it: the worker's after start(), else the owner's.
    bool service();

    /// The tick's frame to fill. Wait-free, allocation-free.
    [[nodiscard]] output_frame& frame() noexcept { return m_mailbox.back(); }
    /// Hands the filled frame to the worker. Wait-free: never blocks on the device.
    void publish() noexcept;

    /// A snapshot of the counters (any thread).
    [[nodiscard]] output_counters counters() const noexcept;
    [[nodiscard]] bool link_up() const noexcept { return m_link_up.load(std::memory_order_relaxed); }

private:
    bool write_frame(const output_frame& f);
    [[nodiscard]] core::micros idle_wait() const noexcept;

    register_link& m_link;
    const monotonic_clock& m_clock;
    backoff_settings m_backoff;
    newest_frame_mailbox<output_frame> m_mailbox;
    io_worker m_thread;
    bool m_stopped = false;
    std::atomic<bool> m_link_up{false};

    // Counters written by one side each, read by anyone.
    std::atomic<std::uint64_t> m_published{0};
    std::atomic<std::uint64_t> m_written{0}, m_timeout{0}, m_exception{0}, m_disconnected{0}, m_io_error{0},
        m_at_stop{0}, m_requests{0}, m_reconnects{0};

    // Worker-only state.
    bool m_have_frame = false; ///< a frame taken but not yet written (it waits for the link)
    bool m_ever_connected = false;
    core::micros m_backoff_us = 0;
    core::micros m_next_attempt = 0;
    // Worker-only scratch, reused every frame (allocated once, at construction).
    std::vector<register_value> m_registers;
    std::vector<coil_value> m_coils;
    std::vector<bool> m_coil_bits;
    std::vector<std::uint16_t> m_words;
    std::vector<request> m_plan;
};

} // namespace kr::hal::modbus
