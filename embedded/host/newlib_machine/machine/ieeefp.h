/* What newlib's <machine/ieeefp.h> says about the target, for compiling newlib's fdlibm float
   functions on x86-64 against glibc's headers (embedded/newlib_libm.cmake): little-endian IEEE
   formats, and the older float math of newlib's Arm build without a double-precision FPU. */
#ifndef VPFLIP_NEWLIB_MACHINE_IEEEFP_H
#define VPFLIP_NEWLIB_MACHINE_IEEEFP_H
#define __IEEE_LITTLE_ENDIAN
#define __OBSOLETE_MATH_DEFAULT 1
#endif
