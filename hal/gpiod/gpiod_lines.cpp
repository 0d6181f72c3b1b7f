#include "kr/hal/gpiod/gpiod_lines.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cstring>

namespace kr::hal::gpiod {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Opens the chip and fetches the lines; on failure fills `message` and returns false.
template <typename Result>
bool open_lines(const std::string& chip_name, const std::vector<unsigned>& offsets, gpiod_chip*& chip,
                gpiod_line_bulk& bulk, Result& result) {
    if (offsets.empty() || offsets.size() > max_lines) {
        result.result = status::invalid;
        result.message =
            "a bank needs 1 to " + std::to_string(max_lines) + " lines, got " + std::to_string(offsets.size());
        return false;
    }
    chip = gpiod_chip_open_lookup(chip_name.c_str());
    if (chip == nullptr) {
        const int err = errno;
        result.result = err == EACCES ? status::io_error : status::invalid;
        result.message = "cannot open GPIO chip \"" + chip_name +
                         "\": " + (err == ENOENT || err == ENODEV ? std::string("no such chip") : errno_text(err));
        return false;
    }
    const unsigned lines = gpiod_chip_num_lines(chip);
    for (unsigned offset : offsets) {
        if (offset >= lines) {
            result.result = status::invalid;
            result.message = "GPIO chip \"" + chip_name + "\" has lines 0…" + std::to_string(lines - 1) +
                             "; there is no line " + std::to_string(offset);
            gpiod_chip_close(chip);
            chip = nullptr;
            return false;
        }
    }
    if (gpiod_chip_get_lines(chip, const_cast<unsigned*>(offsets.data()), static_cast<unsigned>(offsets.size()),
                             &bulk) != 0) {
        result.result = status::io_error;
        result.message = "cannot get lines of \"" + chip_name + "\": " + errno_text(errno);
        gpiod_chip_close(chip);
        chip = nullptr;
        return false;
    }
    return true;
}

template <typename Result>
void request_failed(const std::string& chip_name, gpiod_chip*& chip, Result& result) {
    const int err = errno;
    result.result = err == EBUSY ? status::busy : status::io_error;
    result.message = "cannot request lines of \"" + chip_name + "\": " +
                     (err == EBUSY ? std::string("a line is already in use by another program (or by this rig twice)")
                                   : errno_text(err));
    gpiod_chip_close(chip);
    chip = nullptr;
}

void release(gpiod_chip* chip, gpiod_line_bulk* bulk, std::size_t count) {
    if (chip != nullptr) {
        if (count > 0) {
            gpiod_line_release_bulk(bulk);
        }
        gpiod_chip_close(chip);
    }
}

core::micros micros_of(const timespec& ts) {
    return static_cast<core::micros>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

} // namespace

open_result<gpiod_outputs> gpiod_outputs::open(const std::string& chip, const std::vector<unsigned>& offsets,
                                               const std::string& consumer) {
    open_result<gpiod_outputs> r;
    std::unique_ptr<gpiod_outputs> bank(new gpiod_outputs());
    bank->m_bulk = std::make_unique<gpiod_line_bulk>();
    if (!open_lines(chip, offsets, bank->m_chip, *bank->m_bulk, r)) {
        return r;
    }
    const std::vector<int> low(offsets.size(), 0);
    if (gpiod_line_request_bulk_output(bank->m_bulk.get(), consumer.c_str(), low.data()) != 0) {
        request_failed(chip, bank->m_chip, r);
        return r;
    }
    bank->m_count = offsets.size();
    r.bank = std::move(bank);
    return r;
}

gpiod_outputs::~gpiod_outputs() { release(m_chip, m_bulk.get(), m_count); }

status gpiod_outputs::do_write(std::span<const bool> levels) noexcept {
    for (std::size_t i = 0; i < m_count; ++i) {
        m_values[i] = levels[i] ? 1 : 0;
    }
    return gpiod_line_set_value_bulk(m_bulk.get(), m_values) == 0 ? status::ok : status::io_error;
}

open_result<gpiod_inputs> gpiod_inputs::open(const std::string& chip, const std::vector<unsigned>& offsets,
                                             std::chrono::microseconds debounce, const std::string& consumer) {
    open_result<gpiod_inputs> r;
    std::unique_ptr<gpiod_inputs> bank(new gpiod_inputs());
    bank->m_bulk = std::make_unique<gpiod_line_bulk>();
    if (!open_lines(chip, offsets, bank->m_chip, *bank->m_bulk, r)) {
        return r;
    }
    if (gpiod_line_request_bulk_both_edges_events(bank->m_bulk.get(), consumer.c_str()) != 0) {
        request_failed(chip, bank->m_chip, r);
        return r;
    }
    bank->m_count = offsets.size();
    bank->m_debounce = debounce.count();
    int values[max_lines]{};
    if (gpiod_line_get_value_bulk(bank->m_bulk.get(), values) == 0) {
        for (std::size_t i = 0; i < bank->m_count; ++i) {
            bank->m_lines[i].set_level(values[i] != 0);
        }
    }
    r.bank = std::move(bank);
    return r;
}

gpiod_inputs::~gpiod_inputs() { release(m_chip, m_bulk.get(), m_count); }

// Reads every queued kernel event without waiting, debounces, and queues accepted edges.
void gpiod_inputs::collect() noexcept {
    for (;;) {
        gpiod_line_bulk ready;
        const timespec no_wait{0, 0};
        if (gpiod_line_event_wait_bulk(m_bulk.get(), &no_wait, &ready) != 1) {
            return;
        }
        for (unsigned r = 0; r < gpiod_line_bulk_num_lines(&ready); ++r) {
            gpiod_line* line = gpiod_line_bulk_get_line(&ready, r);
            std::size_t index = 0;
            while (index < m_count && gpiod_line_bulk_get_line(m_bulk.get(), static_cast<unsigned>(index)) != line) {
                ++index;
            }
            gpiod_line_event events[16];
            const int n = gpiod_line_event_read_multiple(line, events, 16);
            for (int e = 0; e < n && index < m_count; ++e) {
                const bool rising = events[e].event_type == GPIOD_LINE_EVENT_RISING_EDGE;
                const core::micros at = micros_of(events[e].ts);
                if (!m_lines[index].accept(rising, at, m_debounce)) {
                    continue; // the tail of a bounce, or too soon after the last change
                }
                if (m_pending_count < sizeof m_pending / sizeof m_pending[0]) {
                    m_pending[m_pending_count++] = {static_cast<std::uint32_t>(index), rising, at};
                }
            }
        }
    }
}

status gpiod_inputs::do_read(std::span<bool> levels) noexcept {
    int values[max_lines]{};
    if (gpiod_line_get_value_bulk(m_bulk.get(), values) != 0) {
        return status::io_error;
    }
    for (std::size_t i = 0; i < m_count; ++i) {
        levels[i] = values[i] != 0;
    }
    return status::ok;
}

status gpiod_inputs::do_take_edges(std::span<edge_event> out, std::size_t& count) noexcept {
    collect();
    count = out.size() < m_pending_count ? out.size() : m_pending_count;
    for (std::size_t i = 0; i < count; ++i) {
        out[i] = m_pending[i];
    }
    for (std::size_t i = count; i < m_pending_count; ++i) {
        m_pending[i - count] = m_pending[i];
    }
    m_pending_count -= count;
    return status::ok;
}

} // namespace kr::hal::gpiod
