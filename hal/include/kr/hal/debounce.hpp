// Contact debounce for one input line, the one rule every input uses (the GPIO backend's
// optional debounce and the player's triggers): an edge that does not change the debounced
// level is ignored (the tail of a bounce), and so is a change closer than `window` to the
// previously accepted change (contact bounce). The first change is always accepted.
#pragma once

#include "kr/core/time.hpp"

namespace kr::hal {

class debounced_line {
public:
    constexpr debounced_line() noexcept = default;
    explicit constexpr debounced_line(bool level) noexcept : m_level(level) {}

    /// Offers an edge (to `rising` at time `at`); returns whether it changed the debounced level.
    constexpr bool accept(bool rising, core::micros at, core::micros window) noexcept {
        if (rising == m_level || (m_seen_change && at - m_last_change < window)) {
            return false;
        }
        m_level = rising;
        m_last_change = at;
        m_seen_change = true;
        return true;
    }
    /// Sets the level without an edge (a read at start-up).
    constexpr void set_level(bool level) noexcept { m_level = level; }
    [[nodiscard]] constexpr bool level() const noexcept { return m_level; }

private:
    bool m_level = false;
    bool m_seen_change = false;
    core::micros m_last_change = 0;
};

} // namespace kr::hal
