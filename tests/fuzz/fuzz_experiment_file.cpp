// libFuzzer target: tiltctl::io::parse_experiment on arbitrary bytes. It must return (an
// experiment or one line naming the source), never crash, hang or throw; a parsed experiment
// must hold only values the file format allows, and pass run_experiment's own checks.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <tiltctl/bench/run_experiment.hpp>
#include <tiltctl/io/experiment_file.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = tiltctl::io::parse_experiment(text, "fuzz.toml");
  if (!r.ok()) {
    const std::string_view msg = r.message();
    if (msg.substr(0, 10) != "fuzz.toml:" || msg.find('\n') != std::string_view::npos) std::abort();
    return 0;
  }
  const tiltctl::bench::ExperimentSpec& s = r.value();
  if (s.name.empty() || s.name.size() > 100) std::abort();
  for (const char c : s.name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) std::abort();
  }
  if (!(s.duration > 0 && s.duration <= 3600 && s.Ts > 0 && s.Ts <= s.duration)) std::abort();
  if (s.substeps < 1 || s.substeps > 1000 || s.sensors.encoder_counts_per_rev < 0) std::abort();
  if (!s.initial_state.allFinite()) std::abort();
  if (!(s.plant.p.alpha_min < s.plant.p.alpha_max)) std::abort();
  const auto& d = s.decoupled;
  if (d.Nx < 1 || d.Nx > 500 || d.Nu < 1 || d.Nu > d.Nx || !(d.alpha_min < d.alpha_max)) {
    std::abort();
  }
  for (const auto* steps : {&s.theta1_reference, &s.theta2_reference}) {
    for (std::size_t i = 0; i < steps->size(); ++i) {
      const auto& st = (*steps)[i];
      if (!(st.t >= 0) || !std::isfinite(st.value) || (i > 0 && !(st.t > (*steps)[i - 1].t))) {
        std::abort();
      }
    }
  }
  if (!tiltctl::bench::detail::check_experiment(s).empty()) std::abort();
  return 0;
}
