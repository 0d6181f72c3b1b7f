// A simulated PCA9685 behind SMBus transfers, as the data sheet describes the chip (NXP, rev. 4):
// 256 byte registers at their power-on values; PRE_SCALE written only while MODE1's SLEEP bit is
// set (ignored otherwise, as on the chip); block writes auto-increment only with MODE1's AI bit
// (else every byte lands in the first register); a 1 written to RESTART clears it; the ALL_LED
// registers load every channel's. And what a test needs: every transfer counted with its bytes,
// failures on demand, a brown-out (all registers back to power-on values), and an adapter
// without block writes. Deterministic, no thread.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "kr/hal/i2c_register_device.hpp"
#include "kr/hal/pca9685_registers.hpp"

namespace kr::hal::sim {

class sim_pca9685 final : public i2c_register_device {
public:
    struct transfer {
        std::uint8_t reg = 0;
        std::vector<std::uint8_t> bytes; ///< written (empty for a read)
        bool block = false;
    };

    explicit sim_pca9685(bool block_writes = true) : m_block(block_writes) { brown_out(); }

    /// Power lost and back: every register at its power-on value (asleep, prescale 0x1E,
    /// every channel fully off).
    void brown_out() noexcept {
        m_regs.fill(0);
        m_regs[pca9685::mode1] = pca9685::mode1_power_on;
        m_regs[pca9685::mode2] = pca9685::mode2_outdrv;
        m_regs[pca9685::pre_scale] = pca9685::pre_scale_power_on;
        for (int n = 0; n < pca9685::channels; ++n) {
            m_regs[static_cast<std::size_t>(pca9685::led0_on_l + 4 * n + 3)] = 0x10;
        }
        m_regs[pca9685::all_led_on_l + 3] = 0x10;
    }
    /// The next `n` transfers fail with `s` (a chip gone: status::timeout).
    void fail_next(int n, status s = status::timeout) noexcept {
        m_fail = n;
        m_fail_with = s;
    }
    /// Every transfer fails while unplugged.
    void unplug(bool gone) noexcept { m_unplugged = gone; }

    [[nodiscard]] std::uint8_t reg(std::uint8_t r) const noexcept { return m_regs[r]; }
    /// Channel n's four LEDn bytes.
    [[nodiscard]] pca9685::channel_bytes channel(std::size_t n) const noexcept {
        const std::size_t r = pca9685::led0_on_l + 4 * n;
        return {m_regs[r], m_regs[r + 1], m_regs[r + 2], m_regs[r + 3]};
    }
    [[nodiscard]] const std::vector<transfer>& transfers() const noexcept { return m_log; }
    void clear_log() noexcept { m_log.clear(); }

private:
    bool failing() noexcept {
        if (m_unplugged) {
            return true;
        }
        if (m_fail > 0) {
            --m_fail;
            return true;
        }
        return false;
    }
    void store(std::uint8_t r, std::uint8_t v) noexcept {
        using namespace pca9685;
        if (r == pre_scale && (m_regs[mode1] & mode1_sleep) == 0) {
            return; // the chip takes a prescale only asleep
        }
        if (r == mode1) {
            v = static_cast<std::uint8_t>(v & ~mode1_restart); // writing 1 clears RESTART
        }
        m_regs[r] = v;
        if (r >= all_led_on_l && r <= all_led_on_l + 3) {
            for (int n = 0; n < channels; ++n) {
                m_regs[static_cast<std::size_t>(led0_on_l + 4 * n + (r - all_led_on_l))] = v;
            }
        }
    }
    status do_write_byte(std::uint8_t r, std::uint8_t v) noexcept override {
        if (failing()) {
            return m_unplugged ? status::timeout : m_fail_with;
        }
        m_log.push_back({r, {v}, false});
        store(r, v);
        return status::ok;
    }
    status do_read_byte(std::uint8_t r, std::uint8_t& v) noexcept override {
        if (failing()) {
            return m_unplugged ? status::timeout : m_fail_with;
        }
        m_log.push_back({r, {}, false});
        v = m_regs[r];
        return status::ok;
    }
    status do_write_block(std::uint8_t r, std::span<const std::uint8_t> bytes) noexcept override {
        if (failing()) {
            return m_unplugged ? status::timeout : m_fail_with;
        }
        m_log.push_back({r, std::vector<std::uint8_t>(bytes.begin(), bytes.end()), true});
        const bool ai = (m_regs[pca9685::mode1] & pca9685::mode1_ai) != 0;
        for (std::size_t i = 0; i < bytes.size(); ++i) {
            store(static_cast<std::uint8_t>(ai ? r + i : r), bytes[i]);
        }
        return status::ok;
    }
    bool do_block_writes() const noexcept override { return m_block; }

    bool m_block;
    std::array<std::uint8_t, 256> m_regs{};
    std::vector<transfer> m_log;
    int m_fail = 0;
    status m_fail_with = status::timeout;
    bool m_unplugged = false;
};

} // namespace kr::hal::sim
