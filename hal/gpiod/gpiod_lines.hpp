// GPIO lines through libgpiod 1.6 (the C API of Debian 12 and Raspberry Pi OS bookworm):
// an output bank and an input bank, each one request for all its lines of a chip.
//
// - Outputs are set in one bulk call per frame from a preallocated buffer (no allocation, one
//   ioctl). Lines start low.
// - Inputs report levels and both edges with the kernel's timestamps (CLOCK_MONOTONIC), with a
//   software debounce: a change closer than `debounce` to the previous accepted change of that
//   line is contact bounce and is ignored.
// - Lines are released and the chip closed when the bank is destroyed.
// - Opening fails with a clear message when the chip or a line is missing or already in use.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "kr/hal/debounce.hpp"
#include "kr/hal/digital_output_bank.hpp"
#include "kr/hal/input_bank.hpp"

struct gpiod_chip;
struct gpiod_line_bulk;

namespace kr::hal::gpiod {

/// At most this many lines per bank (libgpiod 1.6's bulk limit).
inline constexpr std::size_t max_lines = 64;

template <typename Bank>
struct open_result {
    std::unique_ptr<Bank> bank; ///< null on failure
    status result = status::ok;
    std::string message; ///< what went wrong, naming the chip and line
};

class gpiod_outputs final : public digital_output_bank {
public:
    /// Requests `offsets` of `chip` ("gpiochip0", a path, or a label) as outputs, set low.
    [[nodiscard]] static open_result<gpiod_outputs> open(const std::string& chip, const std::vector<unsigned>& offsets,
                                                         const std::string& consumer = "keyrig");
    ~gpiod_outputs() override;
    gpiod_outputs(const gpiod_outputs&) = delete;
    gpiod_outputs& operator=(const gpiod_outputs&) = delete;

private:
    gpiod_outputs() = default;
    std::size_t do_line_count() const noexcept override { return m_count; }
    status do_write(std::span<const bool> levels) noexcept override;

    gpiod_chip* m_chip = nullptr;
    std::unique_ptr<gpiod_line_bulk> m_bulk;
    std::size_t m_count = 0;
    int m_values[max_lines]{};
};

class gpiod_inputs final : public hal::input_bank {
public:
    /// Requests `offsets` of `chip` as inputs with both-edge events.
    [[nodiscard]] static open_result<gpiod_inputs>
    open(const std::string& chip, const std::vector<unsigned>& offsets,
         std::chrono::microseconds debounce = std::chrono::microseconds{0}, const std::string& consumer = "keyrig");
    ~gpiod_inputs() override;
    gpiod_inputs(const gpiod_inputs&) = delete;
    gpiod_inputs& operator=(const gpiod_inputs&) = delete;

private:
    gpiod_inputs() = default;
    std::size_t do_line_count() const noexcept override { return m_count; }
    status do_read(std::span<bool> levels) noexcept override;
    status do_take_edges(std::span<edge_event> out, std::size_t& count) noexcept override;
    void collect() noexcept;

    gpiod_chip* m_chip = nullptr;
    std::unique_ptr<gpiod_line_bulk> m_bulk;
    std::size_t m_count = 0;
    core::micros m_debounce = 0;
    debounced_line m_lines[max_lines]{};
    edge_event m_pending[256]{}; ///< accepted edges not yet taken (oldest first)
    std::size_t m_pending_count = 0;
};

} // namespace kr::hal::gpiod
