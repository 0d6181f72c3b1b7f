// Simulated inputs: level changes scripted at virtual times ("the start button goes down at
// 2.5 s"), delivered as levels and edge events once the clock has passed them. A stuck line
// ignores its script and keeps one level.
#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include "kr/hal/input_bank.hpp"
#include "kr/hal/monotonic_clock.hpp"

namespace kr::hal::sim {

class sim_inputs final : public input_bank {
public:
    sim_inputs(const monotonic_clock& time, std::size_t lines)
        : m_clock(time), m_levels(lines, false), m_stuck(lines) {}

    /// At time `at`, line `line` changes to `level` (a change to the same level is no edge).
    void script(core::micros at, std::uint32_t line, bool level) {
        m_script.push_back({at, line, level});
        std::stable_sort(m_script.begin(), m_script.end(),
                         [](const change& a, const change& b) { return a.at < b.at; });
    }
    /// A press: down at `at`, up `hold` later.
    void press(core::micros at, std::uint32_t line, core::micros hold) {
        script(at, line, true);
        script(at + hold, line, false);
    }
    void stick(std::size_t line, bool level) { m_stuck.at(line) = level; }

private:
    struct change {
        core::micros at;
        std::uint32_t line;
        bool level;
    };

    // Applies every scripted change up to now, queueing an edge for each real level change.
    void catch_up() {
        const core::micros now = m_clock.now();
        while (m_next < m_script.size() && m_script[m_next].at <= now) {
            const change& c = m_script[m_next++];
            if (c.line >= m_levels.size() || m_stuck[c.line]) {
                continue;
            }
            if (m_levels[c.line] != c.level) {
                m_levels[c.line] = c.level;
                m_pending.push_back({c.line, c.level, c.at});
            }
        }
    }

    std::size_t do_line_count() const noexcept override { return m_levels.size(); }
    status do_read(std::span<bool> levels) noexcept override {
        catch_up();
        for (std::size_t i = 0; i < levels.size(); ++i) {
            levels[i] = m_stuck[i] ? *m_stuck[i] : m_levels[i];
        }
        return status::ok;
    }
    status do_take_edges(std::span<edge_event> out, std::size_t& count) noexcept override {
        catch_up();
        count = std::min(out.size(), m_pending.size());
        std::copy_n(m_pending.begin(), count, out.begin());
        m_pending.erase(m_pending.begin(), m_pending.begin() + static_cast<std::ptrdiff_t>(count));
        return status::ok;
    }

    const monotonic_clock& m_clock;
    std::vector<bool> m_levels;
    std::vector<std::optional<bool>> m_stuck;
    std::vector<change> m_script;
    std::size_t m_next = 0;
    std::vector<edge_event> m_pending;
};

} // namespace kr::hal::sim
