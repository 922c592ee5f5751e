// The host's run of the image's flight: the same lines on standard output, main's verdict as the
// exit status.
#include <cstdio>

#include "flight.hpp"
#include "printer.hpp"

int main(int argc, char** argv) {
  vpflip_embedded::Printer out([](const char* text) { std::fputs(text, stdout); });
  out.text("vpflip-embedded host begin").end_line();
  const int code = vpflip_embedded::run_flight(
      out, argc > 1 ? vpflip_embedded::flight_mode(argv[1]) : vpflip_embedded::FlightMode::kFull);
  out.status(code == 0);
  return code;
}
