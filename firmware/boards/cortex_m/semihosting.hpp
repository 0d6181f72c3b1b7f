// ARM semihosting, the debug channel qemu-system-arm (and a debugger) offers bare-metal code:
// text to the host's stderr and an exit status for the qemu process.
#pragma once

namespace kr::baremetal {

/// Writes a NUL-terminated string to the host.
void semihost_write(const char* text) noexcept;

/// Ends the program; qemu exits with `code` (SYS_EXIT_EXTENDED).
[[noreturn]] void semihost_exit(int code) noexcept;

} // namespace kr::baremetal
