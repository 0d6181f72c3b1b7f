// A bank of servo / PWM outputs written a whole frame at a time, as pulse widths in µs
// (servos: typically 500–2500 µs) or duty in 1/65535 (LEDs) — the bank says which.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "kr/hal/status.hpp"

namespace kr::hal {

class servo_output_bank {
public:
    virtual ~servo_output_bank() = default;

    [[nodiscard]] std::size_t channel_count() const noexcept { return do_channel_count(); }

    /// One value per channel; values.size() must equal channel_count() (else status::invalid).
    [[nodiscard]] status write(std::span<const std::uint16_t> values) noexcept {
        if (values.size() != channel_count()) {
            return status::invalid;
        }
        return do_write(values);
    }

private:
    virtual std::size_t do_channel_count() const noexcept = 0;
    virtual status do_write(std::span<const std::uint16_t> values) noexcept = 0;
};

} // namespace kr::hal
