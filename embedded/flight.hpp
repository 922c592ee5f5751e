// What the image flies (flight_main.cpp): run_flight runs the flight code, prints its metrics and
// the stack its step used, and returns 0 when every check held (main's exit status). With
// `trace` it flies only the first periods and prints no flight metrics (QEMU's execution trace).
// flight_step is the step itself, one control period, measured on painted stack; by this name
// tools/embedded_report.py finds its call tree in GCC's call-graph files for the static bound.
#pragma once

#include "printer.hpp"

namespace vpflip_embedded {

int run_flight(Printer& out, bool trace);
void flight_step(void* context);

}  // namespace vpflip_embedded
