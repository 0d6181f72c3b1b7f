// One PCA9685 board as the player's tick sees it: the tick sets the words of the channels it
// drives this tick and publishes the frame, never waiting; an I/O worker takes the newest frame
// and writes what changed — each run of changed channels as one I2C block write of their LEDn
// registers (8 channels at most per transfer), or, when all 16 change to the same bytes, the
// four ALL_LED registers — through an i2c_register_device (Linux i2c-dev, or the simulated chip).
//
// The chip is set up at open (initialise()): asleep, PRE_SCALE, MODE2 totem-pole, awake,
// RESTART, every channel written one by one (those the rig does not use fully off). The worker reads MODE1
// back ten times a second: a board that browned out wakes asleep with its power-on MODE1 and
// prescale, so a MODE1 that is not keyrig's is set up again and every channel rewritten. A
// failed transfer is counted, the frame dropped, and the chip set up again before the next one
// (it may have reset); the player declares the device lost when no frame has been written for
// its fault_after_ms.
//
// As modbus_output, the worker is one step (service()) run on its own thread (keyrig play) or
// stepped by its owner in virtual time (the tests, against hal/sim/sim_pca9685.hpp).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>

#include "kr/hal/i2c_register_device.hpp"
#include "kr/hal/io_worker.hpp"
#include "kr/hal/monotonic_clock.hpp"
#include "kr/hal/newest_frame_mailbox.hpp"
#include "kr/hal/pca9685_registers.hpp"

namespace kr::hal::pca9685 {

struct settings {
    double oscillator_hz = 25'000'000;
    std::uint8_t prescale = 121;
    std::array<channel_kind, channels> kinds{}; ///< unused unless the rig drives the channel
    bool invert = false;                        ///< MODE2 INVRT (an inverting buffer after the chip)
    core::micros check_every_us = 100'000;      ///< MODE1 read back this often
    /// After waking the chip: its oscillator needs 500 µs (data sheet §7.3.1.1). Real time by
    /// default; the tests' virtual time gives its own.
    std::function<void(core::micros)> wait;
};

/// One tick's words: the channels it sets (`set`, bit n for channel n); the others keep theirs.
struct frame {
    std::uint16_t set = 0;
    std::array<std::uint16_t, channels> words{};
    void clear() noexcept { set = 0; }
    void put(std::size_t channel, std::uint16_t word) noexcept {
        if (channel < channels) {
            words[channel] = word;
            set = static_cast<std::uint16_t>(set | (1u << channel));
        }
    }
};

struct counters {
    std::uint64_t published = 0;
    std::uint64_t written = 0;          ///< frames whose changes all reached the chip
    std::uint64_t dropped_replaced = 0; ///< replaced by a newer frame before the worker took them
    std::uint64_t dropped_error = 0;    ///< a transfer failed (the chip is set up again next)
    std::uint64_t dropped_at_stop = 0;
    std::uint64_t errors = 0;     ///< failed transfers, the set-up's and the MODE1 checks' included
    std::uint64_t transfers = 0;  ///< successful I2C transfers
    std::uint64_t setups = 0;     ///< set-ups done (the first included)
    std::uint64_t mode1_lost = 0; ///< MODE1 read back as not keyrig's (a brown-out): set up again
    [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_replaced + dropped_error + dropped_at_stop; }
};

class output {
public:
    /// `chip` and `clock` must outlive the output.
    output(i2c_register_device& chip, const monotonic_clock& clock, settings s);
    ~output();
    output(const output&) = delete;
    output& operator=(const output&) = delete;

    /// Sets the chip up and writes every channel (the rig's at their last words: fully off until
    /// a frame says otherwise). Before start(); the start-up's one check that the chip answers.
    [[nodiscard]] status initialise();
    /// Starts the worker thread. Without it, the owner calls service() itself.
    void start();
    /// Stops the worker; a frame not yet written counts as dropped_at_stop.
    void stop();
    /// One step of the worker: MODE1 checked when due, the newest frame written. False when
    /// there was nothing to do. One thread only.
    bool service();

    [[nodiscard]] frame& next_frame() noexcept { return m_mailbox.back(); }
    void publish() noexcept;
    [[nodiscard]] counters snapshot() const noexcept;
    /// What the worker last wrote to channel `n` (its four bytes), for reports and tests.
    [[nodiscard]] channel_bytes written(std::size_t n) const noexcept { return m_on_chip[n]; }

private:
    status setup();
    status write_changes(bool all_led);
    status write_channels(std::size_t first, std::size_t count);

    i2c_register_device& m_chip;
    const monotonic_clock& m_clock;
    settings m_settings;
    newest_frame_mailbox<frame> m_mailbox;
    io_worker m_thread;
    bool m_stopped = false;

    std::atomic<std::uint64_t> m_published{0}, m_written{0}, m_dropped_error{0}, m_at_stop{0}, m_errors{0},
        m_transfers{0}, m_setups{0}, m_mode1_lost{0};

    // Worker-only.
    bool m_need_setup = true;
    bool m_have_frame = false;
    core::micros m_next_check = 0;
    std::array<std::uint16_t, channels> m_target{};  ///< each channel's newest word
    std::array<channel_bytes, channels> m_on_chip{}; ///< what the chip holds, as far as we know
    std::uint16_t m_known = 0;                       ///< channels whose m_on_chip is known
};

} // namespace kr::hal::pca9685
