// A Modbus device (TCP or RTU): the tick fills the modbus_output's frame and publishes it to the
// output's I/O worker through the newest-frame mailbox — wait-free, so a stalled slave costs
// frames, never ticks.
//
// Two ways to run the worker: on its own thread (keyrig play, against the libmodbus master), or
// stepped by the owner after each tick (keyrig sim, against a simulated slave in virtual time:
// the same mailbox, planning, encoding and accounting, with no thread).
#pragma once

#include <chrono>
#include <memory>
#include <thread>

#include "kr/firmware/player/output_sink.hpp"
#include "kr/hal/modbus/modbus_output.hpp"

namespace kr::player {

class modbus_sink final : public output_sink {
public:
    enum class worker : std::uint8_t { thread, stepped };

    /// Starts the worker now when `mode` is thread (it connects in the background).
    modbus_sink(std::shared_ptr<hal::register_link> link, const hal::monotonic_clock& clock, worker mode,
                hal::modbus::backoff_settings backoff = {})
        : m_link(std::move(link)), m_output(std::make_unique<hal::modbus::modbus_output>(*m_link, clock, backoff)),
          m_mode(mode) {
        if (m_mode == worker::thread) {
            m_output->start();
        }
    }

    [[nodiscard]] hal::modbus::modbus_output* output() noexcept { return m_output.get(); }

    /// Stepped mode: one step of the worker (connect when due, write the newest frame).
    bool service() { return m_output && m_output->service(); }

    /// The full Modbus accounting (after release: as it was at release).
    [[nodiscard]] hal::modbus::output_counters details() const noexcept {
        return m_output ? m_output->counters() : m_details;
    }

private:
    void do_begin_frame() noexcept override {
        if (m_output) {
            m_output->frame().clear();
        }
    }
    void do_set_register(std::uint8_t unit, std::uint16_t address, std::uint16_t word) noexcept override {
        if (m_output && !m_output->frame().add_register(unit, address, word)) {
            m_frame_truncated = true;
        }
    }
    void do_set_coil(std::uint8_t unit, std::uint16_t address, bool on) noexcept override {
        if (m_output && !m_output->frame().add_coil(unit, address, on)) {
            m_frame_truncated = true;
        }
    }
    void do_set_line(std::size_t, bool) noexcept override {}
    void do_publish() noexcept override {
        if (m_output) {
            m_truncated += m_frame_truncated ? 1 : 0;
            m_frame_truncated = false;
            m_output->publish();
        }
    }
    sink_counters do_counters() const noexcept override {
        if (!m_output) {
            return m_final;
        }
        const hal::modbus::output_counters c = m_output->counters();
        return {c.published, c.written, c.dropped(),
                c.dropped_timeout + c.dropped_exception + c.dropped_disconnected + c.dropped_io_error, m_truncated};
    }
    void do_release() noexcept override {
        if (!m_output) {
            return;
        }
        if (m_mode == worker::stepped) {
            (void)m_output->service(); // the last frame (the final pose matters)
        } else {
            // Give the worker a moment to send the last frame, then close; whatever is still
            // pending is counted as dropped at stop.
            const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
            while (m_output->link_up() && std::chrono::steady_clock::now() < give_up) {
                const hal::modbus::output_counters c = m_output->counters();
                if (c.written + c.dropped() >= c.published) {
                    break;
                }
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
        }
        m_output->stop();
        m_final = do_counters();
        m_details = m_output->counters();
        m_output.reset();
    }

    std::shared_ptr<hal::register_link> m_link; // declared first: outlives the output
    std::unique_ptr<hal::modbus::modbus_output> m_output;
    worker m_mode;
    bool m_frame_truncated = false;
    std::uint64_t m_truncated = 0;
    sink_counters m_final;
    hal::modbus::output_counters m_details;
};

} // namespace kr::player
