// The show's input lines (start, stop, e-stop, reset), read once per tick without blocking:
// edges come from the input banks with their timestamps, are debounced here (an edge closer than
// `debounce` to the previous accepted edge of that line is contact bounce), and become events.
// The e-stop also reads its level, so a line that is already active when the player starts —
// or whose edge was lost — still trips it.
#pragma once

#include <array>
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
    [[nodiscard]] bool bound(trigger_role role) const noexcept { return m_roles[index(role)].binding.bank != nullptr; }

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
    std::array<hal::edge_event, 64> m_edges{};
    std::array<bool, 1024> m_levels{};
};

} // namespace kr::player
