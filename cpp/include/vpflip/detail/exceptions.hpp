#pragma once
/// @file detail/exceptions.hpp
/// VPFLIP_HAS_EXCEPTIONS is 1 when the translation unit is compiled with C++ exceptions and 0
/// under -fno-exceptions (a flight-computer build, docs/embedded.md). The flight library's step
/// never throws in either build; the throwing entry points that the host and Python use (they
/// validate and name the offending value in an InvalidArgument) exist only when it is 1, beside
/// the non-throwing forms (try_..., status values) that every build has.

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#define VPFLIP_HAS_EXCEPTIONS 1
#else
#define VPFLIP_HAS_EXCEPTIONS 0
#endif
