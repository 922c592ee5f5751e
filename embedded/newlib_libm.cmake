# The flight code's float functions from source: newlib 3.3's fdlibm (Debian's newlib-source, the
# newlib that libnewlib-arm-none-eabi is built from), compiled by each build with the flight
# code's arithmetic (no contraction into fused multiply-adds) and linked ahead of the C library's
# libm. The image built this way (vpflip_m7_libm_src.elf) and the host float twin built this way
# (vpflip_flight_host_newlib) run the same operations in IEEE single precision, and
# tools/embedded_report.py requires their printed floats to be equal bit for bit. The image that
# links Debian's prebuilt libm instead (vpflip_m7.elf, the one measured) differs from them where
# that libm's GCC fused a product that this build does not (docs/embedded.md, "QEMU against the
# host").
#
# VPFLIP_NEWLIB_LIBM_DIR: newlib/libm of the extracted sources (make embedded extracts them).
set(VPFLIP_NEWLIB_LIBM_DIR "" CACHE PATH "newlib/libm of newlib's sources (empty: no libm from source)")
set(VPFLIP_EMBEDDED_DIR ${CMAKE_CURRENT_LIST_DIR})

function(vpflip_newlib_libm target)
  set(dir ${VPFLIP_NEWLIB_LIBM_DIR})
  # The float functions the flight code calls (sinf, cosf, sincosf, atan2f, asinf, acosf, expf,
  # logf, sqrtf, powf) and the kernels they call, as newlib's obsolete-math build has them (its
  # Arm build without a double-precision FPU: the ELF's __ieee754_expf, __kernel_sinf, ...).
  set(names sf_sin sf_cos kf_sin kf_cos kf_rem_pio2 ef_rem_pio2 wf_sincos
            wf_atan2 ef_atan2 sf_atan wf_asin ef_asin wf_acos ef_acos
            wf_exp ef_exp wf_log ef_log wf_sqrt ef_sqrt wf_pow ef_pow
            sf_fabs sf_floor)
  set(sources)
  foreach(name ${names})
    list(APPEND sources ${dir}/math/${name}.c)
  endforeach()
  list(APPEND sources ${dir}/common/sf_scalbn.c ${dir}/common/sf_copysign.c)
  foreach(source ${sources})
    if(NOT EXISTS ${source})
      message(FATAL_ERROR "VPFLIP_NEWLIB_LIBM_DIR=${dir} has no ${source}: not newlib 3.3's libm")
    endif()
  endforeach()
  add_library(${target} STATIC ${sources})
  # _IEEE_LIBM: the wrappers call the __ieee754 functions directly (no _LIB_VERSION, no errno
  # path; only out-of-domain arguments take it, and the flight code passes none).
  # __OBSOLETE_MATH=1: fdlibm's float functions, as newlib's Arm build without a double FPU.
  # -fno-builtin: the sources define the functions GCC would otherwise fold or replace.
  # -ffp-contract=off: the flight code's rule (flight_build.cmake), on both sides.
  target_compile_definitions(${target} PRIVATE _IEEE_LIBM __OBSOLETE_MATH=1)
  target_include_directories(${target} PRIVATE ${dir}/common)
  if(NOT CMAKE_CROSSCOMPILING)
    # glibc's headers do not say what newlib's <machine/ieeefp.h> says: the host's stand-in.
    target_include_directories(${target} BEFORE PRIVATE ${VPFLIP_EMBEDDED_DIR}/host/newlib_machine)
  endif()
  target_compile_options(${target} PRIVATE -O2 -ffp-contract=off -fno-builtin -w)
endfunction()
