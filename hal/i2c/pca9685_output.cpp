#include "kr/hal/i2c/pca9685_output.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

namespace kr::hal::pca9685 {

output::output(i2c_register_device& chip, const monotonic_clock& clock, settings s)
    : m_chip(chip), m_clock(clock), m_settings(std::move(s)) {
    if (!m_settings.wait) {
        m_settings.wait = [](core::micros us) { std::this_thread::sleep_for(std::chrono::microseconds(us)); };
    }
}

output::~output() { stop(); }

status output::initialise() {
    const status s = setup();
    if (s == status::ok) {
        m_next_check = m_clock.now() + m_settings.check_every_us;
    }
    return s;
}

void output::start() {
    if (!m_stopped) {
        m_thread.start([this] { return service(); },
                       [this] { return std::clamp<core::micros>(m_next_check - m_clock.now(), 1000, 100'000); });
    }
}

void output::stop() {
    if (m_stopped) {
        return;
    }
    m_stopped = true;
    m_thread.stop();
    if (m_have_frame) {
        m_at_stop.fetch_add(1, std::memory_order_relaxed);
        m_have_frame = false;
    }
    if (m_mailbox.take()) {
        m_at_stop.fetch_add(1, std::memory_order_relaxed);
    }
}

void output::publish() noexcept {
    m_mailbox.publish();
    m_published.fetch_add(1, std::memory_order_relaxed);
    m_thread.wake();
}

counters output::snapshot() const noexcept {
    counters c;
    c.published = m_published.load();
    c.written = m_written.load();
    c.dropped_replaced = m_mailbox.dropped();
    c.dropped_error = m_dropped_error.load();
    c.dropped_at_stop = m_at_stop.load();
    c.errors = m_errors.load();
    c.transfers = m_transfers.load();
    c.setups = m_setups.load();
    c.mode1_lost = m_mode1_lost.load();
    return c;
}

// The data sheet's start-up: the prescale can only be written asleep; after waking, the
// oscillator needs 500 µs; RESTART then resumes the outputs. Every channel is rewritten after.
status output::setup() {
    auto step = [&](std::uint8_t reg, std::uint8_t value) {
        const status s = m_chip.write_byte(reg, value);
        (s == status::ok ? m_transfers : m_errors).fetch_add(1, std::memory_order_relaxed);
        return s;
    };
    status s = step(mode1, mode1_sleep | mode1_ai);
    if (s == status::ok) {
        s = step(pre_scale, m_settings.prescale);
    }
    if (s == status::ok) {
        s = step(mode2, static_cast<std::uint8_t>(mode2_outdrv | (m_settings.invert ? mode2_invrt : 0)));
    }
    if (s == status::ok) {
        s = step(mode1, mode1_running);
    }
    if (s == status::ok) {
        m_settings.wait(500);
        s = step(mode1, mode1_running | mode1_restart);
    }
    if (s != status::ok) {
        m_need_setup = true;
        return s;
    }
    m_need_setup = false;
    m_known = 0; // every channel is written again
    m_setups.fetch_add(1, std::memory_order_relaxed);
    // Channel by channel, not through ALL_LED: after a set-up each channel's own registers are
    // written, whatever the chip makes of ALL_LED (a clone, or i2c-stub, may ignore it).
    return write_changes(false);
}

status output::write_channels(std::size_t first, std::size_t count) {
    std::uint8_t bytes[i2c_register_device::max_block];
    for (std::size_t i = 0; i < count; ++i) {
        const channel_bytes b =
            encode(m_settings.kinds[first + i], m_target[first + i], m_settings.oscillator_hz, m_settings.prescale);
        for (std::size_t k = 0; k < 4; ++k) {
            bytes[4 * i + k] = b[k];
        }
    }
    const auto reg = static_cast<std::uint8_t>(led0_on_l + 4 * first);
    if (m_chip.block_writes()) {
        const status s = m_chip.write_block(reg, std::span<const std::uint8_t>(bytes, 4 * count));
        (s == status::ok ? m_transfers : m_errors).fetch_add(1, std::memory_order_relaxed);
        if (s != status::ok) {
            return s;
        }
    } else { // an adapter without block writes: register by register
        for (std::size_t k = 0; k < 4 * count; ++k) {
            const status s = m_chip.write_byte(static_cast<std::uint8_t>(reg + k), bytes[k]);
            (s == status::ok ? m_transfers : m_errors).fetch_add(1, std::memory_order_relaxed);
            if (s != status::ok) {
                return s;
            }
        }
    }
    for (std::size_t i = 0; i < count; ++i) {
        for (std::size_t k = 0; k < 4; ++k) {
            m_on_chip[first + i][k] = bytes[4 * i + k];
        }
        m_known = static_cast<std::uint16_t>(m_known | (1u << (first + i)));
    }
    return status::ok;
}

// What differs from what the chip holds: all 16 to the same bytes through ALL_LED (4 bytes
// instead of 64), else each run of consecutive changed channels, 8 channels a transfer.
status output::write_changes(bool all_led) {
    std::array<channel_bytes, channels> want{};
    std::uint16_t dirty = 0;
    for (std::size_t n = 0; n < channels; ++n) {
        want[n] = encode(m_settings.kinds[n], m_target[n], m_settings.oscillator_hz, m_settings.prescale);
        if ((m_known & (1u << n)) == 0 || want[n] != m_on_chip[n]) {
            dirty = static_cast<std::uint16_t>(dirty | (1u << n));
        }
    }
    if (dirty == 0xffff && all_led) {
        bool same = true;
        for (std::size_t n = 1; n < channels; ++n) {
            same = same && want[n] == want[0];
        }
        if (same && m_chip.block_writes()) {
            const status s = m_chip.write_block(all_led_on_l, want[0]);
            (s == status::ok ? m_transfers : m_errors).fetch_add(1, std::memory_order_relaxed);
            if (s != status::ok) {
                return s;
            }
            m_on_chip.fill(want[0]);
            m_known = 0xffff;
            return status::ok;
        }
    }
    std::size_t n = 0;
    while (n < channels) {
        if ((dirty & (1u << n)) == 0) {
            ++n;
            continue;
        }
        std::size_t count = 0;
        while (n + count < channels && count < i2c_register_device::max_block / 4 &&
               (dirty & (1u << (n + count))) != 0) {
            ++count;
        }
        if (const status s = write_channels(n, count); s != status::ok) {
            return s;
        }
        n += count;
    }
    return status::ok;
}

bool output::service() {
    bool did = false;
    const core::micros now = m_clock.now();
    if (!m_need_setup && now >= m_next_check) {
        m_next_check = now + m_settings.check_every_us;
        std::uint8_t m = 0;
        const status s = m_chip.read_byte(mode1, m);
        (s == status::ok ? m_transfers : m_errors).fetch_add(1, std::memory_order_relaxed);
        if (s != status::ok) {
            m_need_setup = true;
        } else if ((m & static_cast<std::uint8_t>(~mode1_restart)) != mode1_running) {
            m_mode1_lost.fetch_add(1, std::memory_order_relaxed); // browned out (or reset): its set-up is gone
            m_need_setup = true;
        }
        did = true;
    }
    if (m_mailbox.take()) {
        if (m_have_frame) {
            m_dropped_error.fetch_add(1, std::memory_order_relaxed); // the one that waited never went out
        }
        const frame& f = m_mailbox.front();
        for (std::size_t n = 0; n < channels; ++n) {
            if ((f.set & (1u << n)) != 0) {
                m_target[n] = f.words[n];
            }
        }
        m_have_frame = true;
    }
    if (m_need_setup) {
        if (setup() != status::ok) {
            if (m_have_frame) {
                m_dropped_error.fetch_add(1, std::memory_order_relaxed);
                m_have_frame = false;
            }
            return true;
        }
        m_next_check = m_clock.now() + m_settings.check_every_us;
        did = true;
    }
    if (m_have_frame) {
        m_have_frame = false;
        if (write_changes(true) == status::ok) {
            m_written.fetch_add(1, std::memory_order_relaxed);
        } else {
            m_dropped_error.fetch_add(1, std::memory_order_relaxed);
            m_need_setup = true; // it may have reset: set up again before the next frame
        }
        did = true;
    }
    return did;
}

} // namespace kr::hal::pca9685
