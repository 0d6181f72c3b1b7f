#include "kr/hal/modbus/modbus_output.hpp"

#include <algorithm>

namespace kr::hal::modbus {

modbus_output::modbus_output(link_settings link, backoff_settings backoff)
    : m_master(std::move(link)), m_backoff(backoff) {}

modbus_output::~modbus_output() { stop(); }

void modbus_output::start() {
    if (m_running.exchange(true)) {
        return;
    }
    m_registers.reserve(output_frame::max_registers);
    m_coils.reserve(output_frame::max_coils);
    m_coil_bits.reserve(output_frame::max_coils);
    m_words.reserve(max_registers_per_request);
    m_plan.reserve(output_frame::max_registers + output_frame::max_coils);
    m_worker = std::thread([this] { run(); });
}

void modbus_output::stop() {
    if (!m_running.exchange(false)) {
        return;
    }
    m_wake.release();
    m_worker.join();
    m_master.disconnect();
    m_link_up.store(false);
}

void modbus_output::publish() noexcept {
    m_mailbox.publish();
    m_published.fetch_add(1, std::memory_order_relaxed);
    m_wake.release(); // never blocks: at most wakes the worker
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
        result = static_cast<register_bus&>(m_master).write_registers(r.unit, r.address, m_words);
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
            result = static_cast<register_bus&>(m_master).write_coils(r.unit, r.address, std::span(bits, r.count));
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

void modbus_output::run() {
    using clock = std::chrono::steady_clock;
    bool have_frame = false; // a frame taken but not yet written (it waits for the link)
    bool ever_connected = false;
    auto backoff = m_backoff.first;
    auto next_attempt = clock::now();
    while (m_running.load(std::memory_order_acquire)) {
        if (!m_master.connected()) {
            m_link_up.store(false, std::memory_order_relaxed);
            if (clock::now() >= next_attempt) {
                if (m_master.connect() == status::ok) {
                    if (ever_connected) {
                        m_reconnects.fetch_add(1, std::memory_order_relaxed);
                    }
                    ever_connected = true;
                    backoff = m_backoff.first;
                    m_link_up.store(true, std::memory_order_relaxed);
                } else {
                    next_attempt = clock::now() + backoff;
                    backoff = std::min(backoff * 2, m_backoff.max);
                }
            }
        }
        // The newest frame first: a frame waiting for the link is superseded by a newer one.
        if (m_mailbox.take()) {
            if (have_frame) {
                m_disconnected.fetch_add(1, std::memory_order_relaxed);
            }
            have_frame = true;
        }
        if (have_frame && m_master.connected()) {
            const bool ok = write_frame(m_mailbox.front());
            if (ok || m_master.connected()) {
                have_frame = false; // written, or failed for a reason other than the link
            } else {
                m_link_up.store(false, std::memory_order_relaxed);
                next_attempt = clock::now() + backoff;
            }
            continue;
        }
        // Nothing to do now: sleep until a frame arrives or the next connection attempt.
        const auto wait = m_master.connected() ? std::chrono::milliseconds(100)
                                               : std::chrono::duration_cast<std::chrono::milliseconds>(
                                                     std::max(next_attempt - clock::now(), clock::duration::zero()));
        (void)m_wake.try_acquire_for(std::max(wait, std::chrono::milliseconds(1)));
    }
    if (have_frame) {
        m_at_stop.fetch_add(1, std::memory_order_relaxed);
    }
    if (m_mailbox.take()) {
        m_at_stop.fetch_add(1, std::memory_order_relaxed);
    }
}

} // namespace kr::hal::modbus
