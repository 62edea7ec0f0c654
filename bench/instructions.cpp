// Instruction count of one shaper design, for comparing two trees on a machine whose speed
// drifts (the VM's varies by up to 2x within minutes; instruction counts do not). Run under
// `valgrind --tool=callgrind --instr-atstart=no`: only the design between the client requests
// is counted. bench/instructions.sh runs the bench grids this way and prints the medians.
//
//   quell_instructions si I ZETA V        SI at 1 Hz (solve_si, the default fast path)
//   quell_instructions fs WIDTH ZETA N    FS on [1 - W/2, 1 + W/2] Hz, V = 0.05, N samples
//   quell_instructions neg F_HI ZETA P    negative EI at 1 Hz (V = 0.05, peak P) with a 50 %
//                                         limit at F_HI Hz (solve_negative_limited, fast)
//
// Prints "sqp", "active-set", "slsqp" or "none" (which solver answered). Outside valgrind the
// client requests do nothing.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include <valgrind/callgrind.h>

#include "quell/shaping/band.hpp"
#include "quell/shaping/negative.hpp"

namespace {

double number(const char* text, const char* name) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0') {
    std::fprintf(stderr, "quell_instructions: %s = '%s' is not a number\n", name, text);
    std::exit(2);
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string family = argc > 1 ? argv[1] : "";
  if (argc != 5 || (family != "si" && family != "fs" && family != "neg")) {
    std::fprintf(stderr,
                 "usage: quell_instructions si I ZETA V | fs WIDTH ZETA SAMPLES | neg F_HI ZETA P\n"
                 "(run under valgrind --tool=callgrind --instr-atstart=no)\n");
    return 2;
  }
  if (family == "neg") {
    const double f_hi = number(argv[2], "F_HI"), zeta = number(argv[3], "ZETA"),
                 peak = number(argv[4], "P");
    try {
      const std::vector<quell::shaping::ModeLimit> limit{{f_hi, 0.0, 0.5}};
      CALLGRIND_START_INSTRUMENTATION;
      const auto r = quell::shaping::solve_negative_limited(quell::shaping::NegativeKind::kEi, 1.0,
                                                            zeta, peak, 0.05, limit);
      CALLGRIND_STOP_INSTRUMENTATION;
      std::printf("%s\n", !r ? "none" : r->solver.empty() ? "unlimited" : r->solver.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "quell_instructions: %s\n", e.what());
      return 2;
    }
    return 0;
  }
  const bool si = family == "si";
  const double a = number(argv[2], si ? "I" : "WIDTH"), zeta = number(argv[3], "ZETA"),
               c = number(argv[4], si ? "V" : "SAMPLES");
  if (!si && !(c >= 2.0 && c == static_cast<double>(static_cast<long>(c)))) {
    std::fprintf(stderr, "quell_instructions: SAMPLES = %s must be an integer >= 2\n", argv[4]);
    return 2;
  }
  try {
    CALLGRIND_START_INSTRUMENTATION;
    const auto r = si ? quell::shaping::solve_si(1.0, zeta, c, a)
                      : quell::shaping::solve_fs(1.0 - a / 2, 1.0 + a / 2, zeta, 0.05,
                                                 static_cast<std::size_t>(c));
    CALLGRIND_STOP_INSTRUMENTATION;
    std::printf("%s\n", !r ? "none" : r->active_set ? "active-set" : "slsqp");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quell_instructions: %s\n", e.what());
    return 2;
  }
  return 0;
}
