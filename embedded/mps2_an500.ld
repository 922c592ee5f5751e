/* Memory of QEMU's mps2-an500 (Arm AN500: a Cortex-M7), from QEMU's hw/arm/mps2.c:
 *   0x00000000 ZBT SSRAM1, 4 MiB: the image, as a flight computer's flash would hold it
 *   0x20000000 ZBT SSRAM2&3, 4 MiB: data, zeroed data and the stack
 * (0x60000000 PSRAM, 16 MiB, is not used.) The vector table sits at 0x0, where the core reads
 * its initial stack pointer and reset vector (VTOR resets to 0).
 * No heap: there is no .heap section and no _sbrk, so any malloc fails to link. */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The main stack's size, reserved as a section of its own so that the map file and
 * `size -A` show it; the image paints it to measure the step's use (stack_paint.cpp). The step
 * needs 1-4 KiB; construction needs far more: TranslationLqrT's constructor solves eq. 26 with a
 * CareSolverT<6, 3, float> on its stack (a 15 248 B frame, -fstack-usage), which with its callers
 * outgrew 16 KiB and overwrote the self-test's .bss below the stack. */
__stack_size = 20K;

ENTRY(Reset_Handler)

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > CODE

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
  } > CODE

  .rodata : ALIGN(4)
  {
    *(.rodata .rodata.*)
  } > CODE

  /* Unwind tables: the flight code is compiled without exceptions, but libgcc's helpers carry
   * entries; kept so the size accounts for them. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > CODE

  /* Static constructors, run by the reset handler before main. */
  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(.preinit_array))
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE

  /* Initialised data: stored after the code (its load address), copied to RAM at reset. */
  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > CODE
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* The stack grows down from __stack_top; AAPCS wants 8-byte alignment at calls. */
  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_bottom = .;
    . += __stack_size;
    __stack_top = .;
  } > RAM

  /* Destructors of statics never run: the image ends by semihosting exit, a flight computer
   * never returns from main. */
  /DISCARD/ : { *(.fini_array*) *(.fini) }
}
