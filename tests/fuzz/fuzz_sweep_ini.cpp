// Fuzz target: the INI configs of sweeps and studies (studies/sweep_ini.hpp read through
// studies::read_sweep_config, which also reads every value and validates every case). The
// input is written to a scratch file, since the readers take a path. Inputs whose sweep would
// have more than kMaxCases cases are only syntax-checked: read_sweep_config validates every
// case, so a large grid is slow by design, not a hang.

#include <string>

#include "fuzz_support.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"
#include "odilab/studies/closed_loop.hpp"
#include "odilab/studies/sweep.hpp"
#include "odilab/studies/sweep_ini.hpp"

namespace {

constexpr double kMaxCases = 4096;

/// An upper estimate of the number of values of one [sweep] setting.
double values_in(const std::string& text) {
  if (odilab::fuzz::large_range(text)) {
    return kMaxCases + 1;
  }
  try {
    return static_cast<double>(odilab::core::parse_range("x", text).size());
  } catch (const odilab::core::InvalidInput&) {
    double n = 1;
    for (const char c : text) {
      n += (c == ',' || c == '|' || c == ';') ? 1 : 0;
    }
    return n;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace studies = odilab::studies;
  using odilab::fuzz::require;
  // Large point counts are legal but slow to expand: not what this target looks for.
  if (size > 8192) {
    return 0;
  }
  const auto path = odilab::fuzz::scratch_dir() / "sweep.ini";
  odilab::fuzz::write_file(path, odilab::fuzz::as_text(data, size));
  double cases = 1;
  try {
    const studies::IniDocument doc = studies::read_ini_file(path, studies::sweep_schema());
    for (const auto& s : doc.settings) {
      require(!s.value.empty() && !s.key.empty() && s.line >= 1, "setting without key or value");
      if (s.section == "sweep") {
        cases *= values_in(s.value);
      }
    }
  } catch (const odilab::core::InvalidInput&) {
    return 0;
  }
  if (cases > kMaxCases) {
    return 0;
  }
  try {
    const studies::SweepConfig config = studies::read_sweep_config(path, "--config", 1);
    require(config.cases() >= 1, "a sweep without cases");
    for (const std::size_t index : {std::size_t{0}, config.cases() - 1}) {
      const studies::ClosedLoopConfig c = config.case_config(index);
      // get() writes text that set() reads back to the same value.
      studies::ClosedLoopConfig copy;
      for (const auto& name : studies::ClosedLoopConfig::parameter_names()) {
        copy.set(name, c.get(name));
        require(copy.get(name) == c.get(name), "get/set round trip of a parameter");
      }
      copy.validate();
    }
    require(!config.fingerprint().empty(), "empty fingerprint");
  } catch (const odilab::core::InvalidInput&) {
  }
  return 0;
}
