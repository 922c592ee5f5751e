// What the image flies (flight_main.cpp): run_flight runs the flight code, prints its metrics and
// the stack its step used, and returns 0 when every check held (main's exit status).
// flight_step is the step itself, one control period, measured on painted stack; by this name
// tools/embedded_report.py finds its call tree in GCC's call-graph files for the static bound.
#pragma once

#include "printer.hpp"

namespace vpflip_embedded {

int run_flight(Printer& out);
void flight_step(void* context);

}  // namespace vpflip_embedded
