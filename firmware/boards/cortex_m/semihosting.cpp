#include "kr/firmware/boards/cortex_m/semihosting.hpp"

#include <cstdint>

namespace kr::baremetal {
namespace {

constexpr int sys_write0 = 0x04;
constexpr int sys_exit_extended = 0x20;
constexpr std::uint32_t adp_stopped_application_exit = 0x20026;

int semihost_call(int operation, const void* argument) noexcept {
    // r0 = operation, r1 = argument block; the result comes back in r0.
    int result;
    asm volatile("mov r0, %1\n\tmov r1, %2\n\tbkpt 0xAB\n\tmov %0, r0"
                 : "=r"(result)
                 : "r"(operation), "r"(argument)
                 : "r0", "r1", "memory");
    return result;
}

} // namespace

void semihost_write(const char* text) noexcept { semihost_call(sys_write0, text); }

void semihost_exit(int code) noexcept {
    const std::uint32_t block[2] = {adp_stopped_application_exit, static_cast<std::uint32_t>(code)};
    semihost_call(sys_exit_extended, block);
    for (;;) {
    }
}

} // namespace kr::baremetal
