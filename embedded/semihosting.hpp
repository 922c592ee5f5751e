// Arm semihosting: the image's only I/O. Under QEMU (-semihosting-config enable=on) the host
// carries out the call; on a board it needs an attached debugger, without one the bkpt
// instruction escalates to a HardFault.
#pragma once

#include <cstdint>

namespace vpflip_embedded::semihosting {

// Writes a NUL-terminated string to the host's console (SYS_WRITE0).
void write0(const char* text);

// The command line the host passes (SYS_GET_CMDLINE; QEMU: -semihosting-config arg=...), NUL
// terminated, into buffer; false when the host gives none or it does not fit.
bool command_line(char* buffer, std::uint32_t size);
// Ends the program with `code` as the emulator's exit status (SYS_EXIT_EXTENDED with
// ADP_Stopped_ApplicationExit): the plain SYS_EXIT of 32-bit Arm carries no status, only
// "exited normally" or not.
[[noreturn]] void exit(int code);

}  // namespace vpflip_embedded::semihosting
