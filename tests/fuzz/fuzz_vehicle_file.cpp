// libFuzzer target: tiltctl::io::parse_vehicle on arbitrary bytes. It must return (a vehicle or
// one line naming the source), never crash, hang or throw; a parsed vehicle must be valid, build
// through visit_vehicle, survive format_vehicle -> parse_vehicle, and give finite effectiveness.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <tiltctl/dynamics/wrench.hpp>
#include <tiltctl/io/vehicle_file.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = tiltctl::io::parse_vehicle<double>(text, "fuzz.toml");
  if (!r.ok()) {
    const std::string_view msg = r.message();
    if (msg.substr(0, 9) != "fuzz.toml" || msg.find('\n') != std::string_view::npos) std::abort();
    return 0;
  }
  const auto& d = r.value();
  if (d.rotors.empty() || !(d.mass > 0.0) || !d.J.allFinite()) std::abort();
  const auto built = tiltctl::io::visit_vehicle<8>(d, [](const auto& v) {
    using V = std::decay_t<decltype(v)>;
    tiltctl::Matrix<double, 6, V::num_rotors> B;
    tiltctl::effectiveness(v, tiltctl::Matrix<double, V::num_rotors, 2>::Zero().eval(), B);
    return B.allFinite();
  });
  if (d.rotors.size() <= 8 && (!built.ok() || !built.value())) std::abort();
  const auto back = tiltctl::io::parse_vehicle<double>(tiltctl::io::format_vehicle(d), "again");
  if (!back.ok() || back.value().rotors.size() != d.rotors.size()) std::abort();
  return 0;
}
