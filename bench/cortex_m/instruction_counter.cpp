#include "instruction_counter.hpp"

#include "kr/firmware/boards/cortex_m/player/board.hpp"

namespace kr::baremetal {
namespace {

constexpr std::uint32_t full_range = 0x1000000u; // SysTick is a 24-bit down-counter
volatile std::uint32_t g_wraps = 0;
// Instructions per SysTick count as a fraction (calibration).
std::uint64_t g_calibration_instructions = 1;
std::uint64_t g_calibration_counts = 1;

} // namespace

} // namespace kr::baremetal

extern "C" void kr_systick_handler() { kr::baremetal::g_wraps = kr::baremetal::g_wraps + 1; }

namespace kr::baremetal {

void instruction_counter::start() noexcept {
    board::reg(0xE000E014u) = full_range - 1; // SYST_RVR
    board::reg(0xE000E018u) = 0;              // SYST_CVR
    board::reg(0xE000E010u) = 0x7u;           // SYST_CSR: processor clock, interrupt, enable
    // The write cleared the counter; it loads the reload value at its next count, without an
    // interrupt. Counting starts from there.
    while ((board::reg(0xE000E018u) & (full_range - 1)) == 0) {
    }
    g_wraps = 0;
}

std::uint64_t instruction_counter::counts() noexcept {
    // A wrap between the two reads of g_wraps makes the pair inconsistent: read again. A wrap
    // whose interrupt is still pending (ICSR.PENDSTSET) has reloaded the counter but not yet
    // counted: count it here.
    for (;;) {
        const std::uint32_t wraps = g_wraps;
        const std::uint32_t value = board::reg(0xE000E018u) & (full_range - 1);
        const bool pending = (board::reg(0xE000ED04u) & (1u << 26)) != 0;
        if (wraps == g_wraps) {
            const std::uint32_t counted = wraps + (pending && value >= full_range / 2 ? 1u : 0u);
            return std::uint64_t{counted} * full_range + (full_range - 1 - value);
        }
    }
}

bool instruction_counter::calibrate(std::uint32_t turns) noexcept {
    const std::uint64_t empty = [] {
        const std::uint64_t a = counts();
        const std::uint64_t b = counts();
        return b - a;
    }();
    const std::uint64_t before = counts();
    kr_spin_two_instruction_loop(turns);
    const std::uint64_t after = counts();
    g_calibration_counts = after - before > empty ? after - before - empty : 1;
    g_calibration_instructions = 2ull * turns;
    // The board's clock says how many instructions a count is when 1 instruction = 1 ns.
    const std::uint64_t expected_counts = 2ull * turns * board::cpu_hz / 1'000'000'000ull;
    return g_calibration_counts * 100 >= expected_counts * 99 && g_calibration_counts * 100 <= expected_counts * 101;
}

std::uint64_t instruction_counter::instructions(std::uint64_t c) noexcept {
    return (c * g_calibration_instructions + g_calibration_counts / 2) / g_calibration_counts;
}

std::uint32_t instruction_counter::milli_instructions_per_count() noexcept {
    return static_cast<std::uint32_t>(g_calibration_instructions * 1000 / g_calibration_counts);
}

} // namespace kr::baremetal
