// A bank of on/off outputs (LEDs, valves, relays) written a whole frame at a time.
#pragma once

#include <cstddef>
#include <span>

#include "kr/hal/status.hpp"

namespace kr::hal {

class digital_output_bank {
public:
    virtual ~digital_output_bank() = default;

    [[nodiscard]] std::size_t line_count() const noexcept { return do_line_count(); }

    /// Sets every line at once; levels.size() must equal line_count() (else status::invalid).
    [[nodiscard]] status write(std::span<const bool> levels) noexcept {
        if (levels.size() != line_count()) {
            return status::invalid;
        }
        return do_write(levels);
    }

private:
    virtual std::size_t do_line_count() const noexcept = 0;
    virtual status do_write(std::span<const bool> levels) noexcept = 0;
};

} // namespace kr::hal
