// The show's input lines (start, stop, e-stop, reset), read once per tick without blocking:
// edges come from the input banks with their timestamps, are debounced here (an edge closer than
// `debounce` to the previous accepted edge of that line is contact bounce), and become events.
// The e-stop also reads its level, so a line that is already active when the player starts —
// or whose edge was lost — still trips it.
//
// Roles can also be commanded (keyrig serve's MQTT commands), from any thread: a command acts as
// the role's line firing once (commands between two polls count once); a commanded e-stop is
// latched — active, as a line held down, until a commanded reset.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "kr/hal/debounce.hpp"
#include "kr/hal/input_bank.hpp"

namespace kr::player {

enum class trigger_role : std::uint8_t { start, stop, estop, reset };
inline constexpr std::size_t trigger_role_count = 4;

struct trigger_binding {
    hal::input_bank* bank = nullptr;
    std::uint32_t line = 0; ///< index within the bank
    bool active_high = true;
    core::micros debounce = 20'000;
};

struct trigger_events {
    bool start = false; ///< an edge to active since the last poll
    bool stop = false;
    bool estop = false; ///< an edge to active, or the line is active now
    bool reset = false;
    bool estop_active = false; ///< the e-stop line is active now (a reset is refused while it is)
};

class triggers {
public:
    void bind(trigger_role role, const trigger_binding& binding) noexcept;
    /// A line, or commands, give this role (a bound start: the show waits for it, and goes idle
    /// after a play rather than ending).
    [[nodiscard]] bool bound(trigger_role role) const noexcept {
        return m_roles[index(role)].binding.bank != nullptr || m_commands;
    }
    /// From now on every role is also commanded (before the player's first tick).
    void accept_commands() noexcept { m_commands = true; }
    /// The role fires at the next poll, as if its line had. Any thread; never blocks.
    void command(trigger_role role) noexcept;

    /// Everything that happened since the last poll. Never blocks, never allocates.
    [[nodiscard]] trigger_events poll() noexcept;

private:
    static constexpr std::size_t index(trigger_role r) noexcept { return static_cast<std::size_t>(r); }
    struct role_state {
        trigger_binding binding;
        hal::debounced_line line; ///< the debounced raw level
    };
    /// An accepted edge to active?
    bool accept(role_state& r, const hal::edge_event& e) noexcept;

    std::array<role_state, trigger_role_count> m_roles{};
    // Sized for a small microcontroller's RAM (the player holds one set): edges are taken 16 at
    // a time (poll() takes them until the bank has no more), and the e-stop's level is read
    // from banks of up to 64 lines — a gpiod bank's most (hal/gpiod/gpiod_lines.hpp); on a
    // larger bank the e-stop follows its debounced edges instead.
    std::array<hal::edge_event, 16> m_edges{};
    std::array<bool, 64> m_levels{};
    bool m_commands = false;
    // Plain loads and stores (lock-free on a Cortex-M0 too): a command that lands between the
    // poll's load and its store merges into the event that poll reports.
    std::array<std::atomic<bool>, trigger_role_count> m_commanded{};
    std::atomic<bool> m_estop_commanded{false}; ///< latched until a commanded reset
};

} // namespace kr::player
