// A Modbus device (TCP or RTU): the tick fills the modbus_output's frame and publishes it to the
// output's I/O worker through the newest-frame mailbox — wait-free, so a stalled slave costs
// frames, never ticks.
#pragma once

#include <chrono>
#include <memory>
#include <thread>

#include "kr/hal/modbus/modbus_output.hpp"
#include "kr/firmware/player/output_sink.hpp"

namespace kr::player {

class modbus_sink final : public output_sink {
public:
    explicit modbus_sink(std::unique_ptr<hal::modbus::modbus_output> output) : m_output(std::move(output)) {}
    [[nodiscard]] hal::modbus::modbus_output* output() noexcept { return m_output.get(); }

private:
    void do_begin_frame() noexcept override {
        if (m_output) {
            m_output->frame().clear();
        }
    }
    void do_set_register(std::uint8_t unit, std::uint16_t address, std::uint16_t word) noexcept override {
        if (m_output) {
            (void)m_output->frame().add_register(unit, address, word);
        }
    }
    void do_set_coil(std::uint8_t unit, std::uint16_t address, bool on) noexcept override {
        if (m_output) {
            (void)m_output->frame().add_coil(unit, address, on);
        }
    }
    void do_set_line(std::size_t, bool) noexcept override {}
    void do_publish() noexcept override {
        if (m_output) {
            m_output->publish();
        }
    }
    sink_counters do_counters() const noexcept override {
        if (!m_output) {
            return m_final;
        }
        const hal::modbus::output_counters c = m_output->counters();
        return {c.published, c.written, c.dropped(),
                c.dropped_timeout + c.dropped_exception + c.dropped_disconnected + c.dropped_io_error};
    }
    void do_release() noexcept override {
        if (m_output) {
            // Give the worker a moment to send the last frame (the final pose matters), then
            // close; whatever is still pending is counted as dropped at stop.
            const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
            while (m_output->link_up() && std::chrono::steady_clock::now() < give_up) {
                const hal::modbus::output_counters c = m_output->counters();
                if (c.written + c.dropped() >= c.published) {
                    break;
                }
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
            m_output->stop();
            m_final = do_counters();
            m_details = m_output->counters();
            m_output.reset();
        }
    }

public:
    /// The full Modbus accounting (after release: as it was at release).
    [[nodiscard]] hal::modbus::output_counters details() const noexcept {
        return m_output ? m_output->counters() : m_details;
    }

private:
    std::unique_ptr<hal::modbus::modbus_output> m_output;
    sink_counters m_final;
    hal::modbus::output_counters m_details;
};

} // namespace kr::player
