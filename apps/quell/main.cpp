// quell: vibration-free machine commands from the command line.
// Results go to stdout, messages to stderr; exit 0 ok, 1 no solution, 2 bad input.

#include <exception>
#include <iostream>
#include <stdexcept>

#include "common.hpp"
#include "quell/core/validate.hpp"
#include "quell/core/units.hpp"

namespace quell::cli {

void ModeOptions::add_to(CLI::App& app, bool required) {
  auto* f = app.add_option("--freq", freq_hz,
                           "undamped natural frequency of the mode, Hz (> 0)");
  auto* fd = app.add_option("--damped-freq", damped_freq_hz,
                            "damped (ringing) frequency of the mode, Hz; converted with --zeta");
  f->excludes(fd);
  fd->excludes(f);
  app.add_option("--zeta", zeta, "damping ratio of the mode, in [0, 1)")->capture_default_str();
  (void)required;  // presence is checked in frequency_hz() so the message names both options
}

double ModeOptions::frequency_hz() const {
  if (freq_hz && damped_freq_hz)
    fail_input("quell", "give either --freq or --damped-freq, not both");
  if (!freq_hz && !damped_freq_hz)
    fail_input("quell", "--freq HZ (undamped) or --damped-freq HZ is required");
  if (freq_hz) return *freq_hz;
  require_positive("quell", "--damped-freq", *damped_freq_hz, "Hz");
  require_damping("quell", "--zeta", zeta);
  return undamped_frequency_hz(*damped_freq_hz, zeta);
}

}  // namespace quell::cli

int main(int argc, char** argv) {
  using namespace quell::cli;
  CLI::App app{"quell: plan, time, input-shape and simulate vibration-free machine motion.\n"
               "Exit codes: 0 ok, 1 no solution, 2 bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "quell 0.1.0");
  add_shaper_commands(app);
  add_profile_command(app);
  add_evaluate_command(app);
  add_demo_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help (exit 0) or the parse error
    return code == 0 ? kOk : kBadInput;
  } catch (const NoSolutionError& e) {
    std::cerr << "quell: no solution: " << e.reason << '\n';
    return kNoSolution;
  } catch (const std::invalid_argument& e) {
    std::cerr << "quell: bad input: " << e.what() << '\n';
    return kBadInput;
  } catch (const nlohmann::ordered_json::exception& e) {
    std::cerr << "quell: bad input: " << e.what() << '\n';
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "quell: error: " << e.what() << '\n';
    return kBadInput;
  }
  return kOk;
}
