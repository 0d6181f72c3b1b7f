#include "kr/core/number/wide_int.hpp"

namespace kr::core::detail {

#if defined(__thumb__)
udiv_result udiv64_32_steps(std::uint32_t hi, std::uint32_t lo, std::uint32_t d) noexcept {
    // Each step: (hi:lo) <<= 1 (adds/adcs; the carry out is the bit that left hi). The remainder
    // is at least d when that bit was set (hi < d held before the shift, so the true value
    // 2^32 + hi is below 2d and hi − d mod 2^32 is right) or when hi >= d; then it subtracts d
    // and the quotient bit, 1, goes into the bit of lo that the shift emptied.
    // GCC hands Thumb-1 inline assembly to the assembler in the old divided syntax: switch.
    asm(
#if defined(__ARM_ARCH_6M__)
        ".syntax unified\n\t"
#endif
        ".rept 32\n\t"
        "adds %[lo], %[lo], %[lo]\n\t"
        "adcs %[hi], %[hi], %[hi]\n\t"
        "bcs 1f\n\t"
        "cmp %[hi], %[d]\n\t"
        "bcc 2f\n"
        "1:\n\t"
        "subs %[hi], %[hi], %[d]\n\t"
        "adds %[lo], %[lo], #1\n"
        "2:\n\t"
        ".endr\n\t"
#if defined(__ARM_ARCH_6M__)
        ".syntax divided\n\t"
#endif
        : [hi] "+l"(hi), [lo] "+l"(lo)
        : [d] "l"(d)
        : "cc");
    return {lo, hi, false};
}
#endif

} // namespace kr::core::detail
