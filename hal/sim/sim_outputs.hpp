// Simulated output banks: every write is recorded with its virtual time, faults are scripted,
// and a line can be stuck (it keeps its level whatever is written, like a welded relay).
//
// Recording appends to a vector; reserve() before a run to keep the tick allocation-free.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "kr/hal/digital_output_bank.hpp"
#include "kr/hal/monotonic_clock.hpp"
#include "kr/hal/servo_output_bank.hpp"
#include "kr/hal/sim/sim_faults.hpp"

namespace kr::hal::sim {

template <typename Value>
struct recorded_frame {
    core::micros at = 0;
    std::vector<Value> values; ///< what the outputs show after the write (stuck lines applied)
};

class sim_digital_outputs final : public digital_output_bank {
public:
    sim_digital_outputs(const monotonic_clock& time, std::size_t lines)
        : m_clock(time), m_levels(lines, false), m_stuck(lines) {}

    fault_script& faults() noexcept { return m_faults; }
    /// From now on line `line` stays at `level` whatever is written.
    void stick(std::size_t line, bool level) { m_stuck.at(line) = level, m_levels.at(line) = level; }
    void reserve(std::size_t frames) { m_frames.reserve(frames); }
    /// Whether every frame is kept (for tests that read them back; on by default). A long
    /// simulation turns it off: the levels are all it needs, and memory stays flat.
    void keep_frames(bool keep) { m_keep_frames = keep; }

    [[nodiscard]] const std::vector<recorded_frame<bool>>& frames() const noexcept { return m_frames; }
    [[nodiscard]] const std::vector<bool>& levels() const noexcept { return m_levels; }

private:
    std::size_t do_line_count() const noexcept override { return m_levels.size(); }
    status do_write(std::span<const bool> levels) noexcept override {
        const core::micros now = m_clock.now();
        if (const status s = m_faults.at(now); s != status::ok) {
            return s;
        }
        for (std::size_t i = 0; i < levels.size(); ++i) {
            m_levels[i] = m_stuck[i] ? *m_stuck[i] : levels[i];
        }
        if (m_keep_frames) {
            m_frames.push_back({now, m_levels});
        }
        return status::ok;
    }

    const monotonic_clock& m_clock;
    std::vector<bool> m_levels;
    std::vector<std::optional<bool>> m_stuck;
    fault_script m_faults;
    std::vector<recorded_frame<bool>> m_frames;
    bool m_keep_frames = true;
};

class sim_servo_outputs final : public servo_output_bank {
public:
    sim_servo_outputs(const monotonic_clock& time, std::size_t channels) : m_clock(time), m_values(channels, 0) {}

    fault_script& faults() noexcept { return m_faults; }
    void reserve(std::size_t frames) { m_frames.reserve(frames); }
    [[nodiscard]] const std::vector<recorded_frame<std::uint16_t>>& frames() const noexcept { return m_frames; }
    [[nodiscard]] const std::vector<std::uint16_t>& values() const noexcept { return m_values; }

private:
    std::size_t do_channel_count() const noexcept override { return m_values.size(); }
    status do_write(std::span<const std::uint16_t> values) noexcept override {
        const core::micros now = m_clock.now();
        if (const status s = m_faults.at(now); s != status::ok) {
            return s;
        }
        m_values.assign(values.begin(), values.end());
        m_frames.push_back({now, m_values});
        return status::ok;
    }

    const monotonic_clock& m_clock;
    std::vector<std::uint16_t> m_values;
    fault_script m_faults;
    std::vector<recorded_frame<std::uint16_t>> m_frames;
};

} // namespace kr::hal::sim
