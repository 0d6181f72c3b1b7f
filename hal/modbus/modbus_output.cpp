#include "kr/hal/modbus/modbus_output.hpp"

#include <algorithm>

namespace kr::hal::modbus {

modbus_output::modbus_output(register_link& link, const monotonic_clock& clock, backoff_settings backoff)
    : m_link(link), m_clock(clock), m_backoff(backoff) {
    m_registers.reserve(output_frame::max_registers);
    m_coils.reserve(output_frame::max_coils);
    m_coil_bits.reserve(output_frame::max_coils);
    m_words.reserve(max_registers_per_request);
    m_plan.reserve(output_frame::max_registers + output_frame::max_coils);
    m_backoff_us = std::chrono::duration_cast<std::chrono::microseconds>(m_backoff.first).count();
    m_next_attempt = m_clock.now();
}

modbus_output::~modbus_output() { stop(); }

void modbus_output::start() {
    if (!m_stopped) {
        m_thread.start([this] { return service(); }, [this] { return idle_wait(); });
    }
}

void modbus_output::stop() {
    if (m_stopped) {
        return;
    }
    m_stopped = true;
    m_thread.stop();
    // A frame taken but never written, or one still in the mailbox, did not reach the device.
    if (m_have_frame) {
        m_at_stop.fetch_add(1, std::memory_order_relaxed);
        m_have_frame = false;
    }
    if (m_mailbox.take()) {
        m_at_stop.fetch_add(1, std::memory_order_relaxed);
    }
    m_link.disconnect();
    m_link_up.store(false);
}

void modbus_output::publish() noexcept {
    m_mailbox.publish();
    m_published.fetch_add(1, std::memory_order_relaxed);
    m_thread.wake(); // never blocks: at most wakes the worker (stepped: nobody waits)
}

output_counters modbus_output::counters() const noexcept {
    output_counters c;
    c.published = m_published.load();
    c.written = m_written.load();
    c.dropped_replaced = m_mailbox.dropped();
    c.dropped_timeout = m_timeout.load();
    c.dropped_exception = m_exception.load();
    c.dropped_disconnected = m_disconnected.load();
    c.dropped_io_error = m_io_error.load();
    c.dropped_at_stop = m_at_stop.load();
    c.requests = m_requests.load();
    c.reconnects = m_reconnects.load();
    return c;
}

// Writes one frame: true if every request succeeded; otherwise counts the reason.
bool modbus_output::write_frame(const output_frame& f) {
    m_registers.assign(f.registers, f.registers + f.register_count);
    m_coils.assign(f.coils, f.coils + f.coil_count);
    status result = status::ok;
    plan_register_requests(m_registers, m_plan);
    for (const request& r : m_plan) {
        m_words.clear();
        for (std::size_t i = 0; i < r.count; ++i) {
            m_words.push_back(m_registers[r.first + i].value);
        }
        result = static_cast<register_bus&>(m_link).write_registers(r.unit, r.address, m_words);
        if (result != status::ok) {
            break;
        }
        m_requests.fetch_add(1, std::memory_order_relaxed);
    }
    if (result == status::ok) {
        plan_coil_requests(m_coils, m_plan);
        for (const request& r : m_plan) {
            m_coil_bits.clear();
            for (std::size_t i = 0; i < r.count; ++i) {
                m_coil_bits.push_back(m_coils[r.first + i].value);
            }
            // std::vector<bool> has no contiguous storage: copy into a bool array.
            bool bits[max_coils_per_request];
            std::copy(m_coil_bits.begin(), m_coil_bits.end(), bits);
            result = static_cast<register_bus&>(m_link).write_coils(r.unit, r.address, std::span(bits, r.count));
            if (result != status::ok) {
                break;
            }
            m_requests.fetch_add(1, std::memory_order_relaxed);
        }
    }
    switch (result) {
    case status::ok: m_written.fetch_add(1, std::memory_order_relaxed); return true;
    case status::timeout: m_timeout.fetch_add(1, std::memory_order_relaxed); break;
    case status::exception_reply: m_exception.fetch_add(1, std::memory_order_relaxed); break;
    case status::disconnected: break; // the caller keeps the frame for after the reconnect
    default: m_io_error.fetch_add(1, std::memory_order_relaxed); break;
    }
    return false;
}

bool modbus_output::service() {
    const core::micros now = m_clock.now();
    const core::micros max_backoff = std::chrono::duration_cast<std::chrono::microseconds>(m_backoff.max).count();
    if (!m_link.connected()) {
        m_link_up.store(false, std::memory_order_relaxed);
        if (now >= m_next_attempt) {
            if (m_link.connect() == status::ok) {
                if (m_ever_connected) {
                    m_reconnects.fetch_add(1, std::memory_order_relaxed);
                }
                m_ever_connected = true;
                m_backoff_us = std::chrono::duration_cast<std::chrono::microseconds>(m_backoff.first).count();
                m_link_up.store(true, std::memory_order_relaxed);
            } else {
                m_next_attempt = m_clock.now() + m_backoff_us;
                m_backoff_us = std::min(m_backoff_us * 2, max_backoff);
            }
        }
    }
    // The newest frame first: a frame waiting for the link is superseded by a newer one.
    if (m_mailbox.take()) {
        if (m_have_frame) {
            m_disconnected.fetch_add(1, std::memory_order_relaxed);
        }
        m_have_frame = true;
    }
    if (m_have_frame && m_link.connected()) {
        const bool ok = write_frame(m_mailbox.front());
        if (ok || m_link.connected()) {
            m_have_frame = false; // written, or failed for a reason other than the link
        } else {
            m_link_up.store(false, std::memory_order_relaxed);
            m_next_attempt = m_clock.now() + m_backoff_us;
        }
        return true;
    }
    return false;
}

core::micros modbus_output::idle_wait() const noexcept {
    // Nothing to do now: sleep until a frame arrives or the next connection attempt.
    constexpr core::micros idle = 100'000;
    const core::micros until_attempt = m_next_attempt - m_clock.now();
    return std::max<core::micros>(1000, m_link.connected() ? idle : std::min(idle, until_attempt));
}

} // namespace kr::hal::modbus
