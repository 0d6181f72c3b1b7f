// A PCA9685 board (rig device type "pca9685"): the tick puts each PCA channel's word — its
// register address is the channel — into the output's frame and publishes it to the I/O worker
// (hal/i2c/pca9685_output.hpp), wait-free: a bus that stalls costs frames, never ticks.
// Worker on its own thread (keyrig play, over i2c-dev) or stepped by the owner after each tick
// (the tests, over the simulated chip in virtual time).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "kr/firmware/player/output_sink.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/hal/i2c/pca9685_output.hpp"

namespace kr::player {

/// The worker's settings for rig device `device` (a pca9685): its prescale and oscillator, and
/// what each of its 16 channels carries (unused ones are kept fully off).
[[nodiscard]] hal::pca9685::settings pca9685_settings_for(const rig::rig_model& rig, const std::string& device);

class pca9685_sink final : public output_sink {
public:
    enum class worker : std::uint8_t { thread, stepped };

    pca9685_sink(std::shared_ptr<hal::i2c_register_device> chip, const hal::monotonic_clock& clock,
                 hal::pca9685::settings settings, worker mode)
        : m_chip(std::move(chip)),
          m_output(std::make_unique<hal::pca9685::output>(*m_chip, clock, std::move(settings))), m_mode(mode) {}

    /// Sets the chip up (before the first tick; a chip that does not answer is a start-up
    /// error), then starts the worker in thread mode.
    [[nodiscard]] hal::status initialise() {
        const hal::status s = m_output->initialise();
        if (s == hal::status::ok && m_mode == worker::thread) {
            m_output->start();
        }
        return s;
    }
    /// Stepped mode: one step of the worker.
    bool service() { return m_output && m_output->service(); }
    [[nodiscard]] hal::pca9685::output* output() noexcept { return m_output.get(); }
    /// The worker's full accounting (after release: as it was at release).
    [[nodiscard]] hal::pca9685::counters details() const noexcept {
        return m_output ? m_output->snapshot() : m_details;
    }

private:
    void do_begin_frame() noexcept override {
        if (m_output) {
            m_output->next_frame().clear();
        }
    }
    void do_set_register(std::uint8_t, std::uint16_t address, std::uint16_t word) noexcept override {
        if (m_output) {
            m_output->next_frame().put(address, word);
        }
    }
    void do_set_coil(std::uint8_t, std::uint16_t, bool) noexcept override {}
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
        const hal::pca9685::counters c = m_output->snapshot();
        return {c.published, c.written, c.dropped(), c.errors, 0};
    }
    void do_release() noexcept override {
        if (!m_output) {
            return;
        }
        if (m_mode == worker::stepped) {
            (void)m_output->service(); // the last frame (the final pose matters)
        } else {
            const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
            while (std::chrono::steady_clock::now() < give_up) {
                const hal::pca9685::counters c = m_output->snapshot();
                if (c.written + c.dropped() >= c.published) {
                    break;
                }
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
        }
        m_output->stop();
        m_final = do_counters();
        m_details = m_output->snapshot();
        m_output.reset();
        m_chip.reset(); // the bus closed
    }

    std::shared_ptr<hal::i2c_register_device> m_chip; // declared first: outlives the output
    std::unique_ptr<hal::pca9685::output> m_output;
    worker m_mode;
    sink_counters m_final;
    hal::pca9685::counters m_details;
};

} // namespace kr::player
