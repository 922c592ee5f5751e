// Reset and exceptions of the Cortex-M7 image: the vector table, the reset path (FPU on, .data
// copied, .bss zeroed, static constructors, main, semihosting exit with main's code) and the
// handler of every other exception, which reports the fault and exits non-zero.
#include <cstddef>
#include <cstdint>

#include "printer.hpp"
#include "semihosting.hpp"

// From the linker script.
extern "C" {
extern std::uint32_t __stack_top[];
extern std::uint32_t __data_start[], __data_end[], __data_load[];
extern std::uint32_t __bss_start[], __bss_end[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
void Reset_Handler();
void Fault_Handler();
}

int main();

namespace {

// The exit status of a run that ended in an exception other than reset (main returns 0 or 1).
constexpr int kFaultExitCode = 3;

// System Control Block registers (Armv7-M Architecture Reference Manual, B3.2).
volatile std::uint32_t& scb(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kCfsr = 0xE000ED28;  // configurable fault status
constexpr std::uintptr_t kHfsr = 0xE000ED2C;  // HardFault status
constexpr std::uintptr_t kMmfar = 0xE000ED34;  // MemManage fault address
constexpr std::uintptr_t kBfar = 0xE000ED38;   // BusFault address

// C++ part of the reset path, entered with the FPU already on.
[[noreturn]] void start() {
  for (std::uint32_t *from = __data_load, *to = __data_start; to < __data_end;) *to++ = *from++;
  for (std::uint32_t* word = __bss_start; word < __bss_end;) *word++ = 0;
  for (auto constructor = __init_array_start; constructor < __init_array_end; ++constructor) {
    (*constructor)();
  }
  vpflip_embedded::semihosting::exit(main());
}

}  // namespace

// Naked: no prologue may touch memory or FP registers before the FPU is on. CPACR (0xE000ED88)
// bits 20-23 give full access to CP10 and CP11, the FPU; the barriers make the change take effect
// before the first FP instruction, which the compiler may emit anywhere in start() (e.g. a copy
// through s-registers).
extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b %0\n" ::"i"(start));
}

// Which exception, the status registers and where it happened (the PC the exception stacked),
// printed as one line, then exit. The stacked frame is on the main stack: the image never
// switches to the process stack.
extern "C" [[noreturn]] void fault_report(const std::uint32_t* frame) {
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  vpflip_embedded::Printer out(vpflip_embedded::semihosting::write0);
  out.text("fault exception ").decimal(ipsr & 0x1FFu);
  out.text(" cfsr ").hex(scb(kCfsr)).text(" hfsr ").hex(scb(kHfsr));
  out.text(" mmfar ").hex(scb(kMmfar)).text(" bfar ").hex(scb(kBfar));
  out.text(" pc ").hex(frame[6]).text(" lr ").hex(frame[5]).end_line();
  out.status(false);
  vpflip_embedded::semihosting::exit(kFaultExitCode);
}

// Naked: hands the exception frame's address (the MSP on entry) to fault_report untouched.
extern "C" __attribute__((naked, noreturn)) void Fault_Handler() {
  asm volatile(
      "mrs r0, msp\n"
      "b fault_report\n");
}

// The Armv7-M vector table: the initial stack pointer, then the 15 system exceptions. No
// interrupt is ever enabled, so the external ones are left out.
using Vector = void (*)();
extern "C" __attribute__((section(".vectors"), used)) const Vector vector_table[16] = {
    reinterpret_cast<Vector>(__stack_top),
    Reset_Handler,
    Fault_Handler,  // NMI
    Fault_Handler,  // HardFault
    Fault_Handler,  // MemManage
    Fault_Handler,  // BusFault
    Fault_Handler,  // UsageFault
    nullptr,        // reserved
    nullptr,
    nullptr,
    nullptr,
    Fault_Handler,  // SVCall
    Fault_Handler,  // DebugMonitor
    nullptr,        // reserved
    Fault_Handler,  // PendSV
    Fault_Handler,  // SysTick
};
