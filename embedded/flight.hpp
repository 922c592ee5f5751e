// What the image flies: run_flight (flight_main.cpp) runs the flight code, prints its metrics and
// the stack its step used, and returns 0 when every check held (main's exit status).
#pragma once

#include "printer.hpp"

namespace vpflip_embedded {

int run_flight(Printer& out);

}  // namespace vpflip_embedded
