// What the image flies (flight_main.cpp): run_flight runs the flight code, prints its metrics and
// the stack its step used, and returns 0 when every check held (main's exit status). The other
// modes print no flight metrics: kTrace flies only the first periods (QEMU's execution trace),
// kDump the whole flight printing each step's output (where two builds part, to the bit).
// flight_step is the step itself, one control period, measured on painted stack; by this name
// tools/embedded_report.py finds its call tree in GCC's call-graph files for the static bound.
#pragma once

#include "printer.hpp"

namespace vpflip_embedded {

/// Chosen by the command line's word: none, "trace" or "dump".
enum class FlightMode { kFull, kTrace, kDump };

/// The mode a command line names (its first "trace" or "dump"; else kFull).
FlightMode flight_mode(const char* command_line);

int run_flight(Printer& out, FlightMode mode);
void flight_step(void* context);

}  // namespace vpflip_embedded
