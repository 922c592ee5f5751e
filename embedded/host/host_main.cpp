// The host's run of the image's flight: the same lines on standard output, main's verdict as the
// exit status.
#include <cstdio>
#include <cstring>

#include "flight.hpp"
#include "printer.hpp"

int main(int argc, char** argv) {
  vpflip_embedded::Printer out([](const char* text) { std::fputs(text, stdout); });
  out.text("vpflip-embedded host begin").end_line();
  const bool trace = argc > 1 && std::strcmp(argv[1], "trace") == 0;
  const int code = vpflip_embedded::run_flight(out, trace);
  out.status(code == 0);
  return code;
}
