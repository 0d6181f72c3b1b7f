// Instructions counted on a Cortex-M image under qemu-system-arm with `-icount shift=0`: QEMU then
// advances virtual time by exactly 1 ns per instruction, so SysTick (which counts virtual time in
// processor-clock periods) becomes an instruction counter that no host load can disturb. How
// many instructions one SysTick count is depends on the board model's clock (micro:bit 16 MHz:
// 62.5), so the image calibrates it on a loop of known length instead of assuming it.
//
// Run without -icount the same image prints figures in host time, which mean nothing: the
// calibration catches that (a loop of 2 instructions per turn must come out at 2).
#pragma once

#include <cstdint>

/// `turns` (> 0) turns of subs/bne: exactly 2·turns instructions, and a call and a return
/// (spin_loop.S).
extern "C" void kr_spin_two_instruction_loop(std::uint32_t turns) noexcept;

namespace kr::baremetal {

class instruction_counter {
public:
    /// SysTick free-running over its whole 24-bit range, interrupt on (to count wraps).
    static void start() noexcept;
    /// SysTick counts since start(), monotonic.
    [[nodiscard]] static std::uint64_t counts() noexcept;
    /// Calibrates on `turns` turns of a 2-instruction loop; true if the counter counts
    /// instructions (the loop's measured length within 1 % of 2 per turn at the board's clock).
    [[nodiscard]] static bool calibrate(std::uint32_t turns) noexcept;
    /// Instructions in `c` SysTick counts (calibrated).
    [[nodiscard]] static std::uint64_t instructions(std::uint64_t c) noexcept;
    /// Instructions per count ×1000 (calibrated), for the log.
    [[nodiscard]] static std::uint32_t milli_instructions_per_count() noexcept;

    /// Runs f() and returns its instructions and one reading of the counter (subtract an empty
    /// measure() to remove it).
    template <typename F>
    [[nodiscard]] static std::uint64_t measure(F&& f) noexcept {
        const std::uint64_t before = counts();
        f();
        const std::uint64_t after = counts();
        return instructions(after - before);
    }
};

} // namespace kr::baremetal
