#pragma once
/// \file
/// The drivers of the pin plan over a sysfs tree: four SysfsPwm outputs (ESC 1/2, servo 1/2)
/// and two eQEP counters (counter subsystem or legacy driver), opened the same way on every
/// backend: the board's /sys (PosixSysfs "/"), a fake tree (PosixSysfs "<dir>") or the
/// simulated bench's in-memory tree (MemorySysfs). With the I2C bus and the clock of the
/// backend they make the BenchHardware the app runs on. Design time.
#include <array>
#include <chrono>
#include <csignal>
#include <memory>
#include <string>

#include <tiltctl/core/result.hpp>

#include "trbc/app/bench_app.hpp"
#include "trbc/app/config.hpp"
#include "trbc/drivers/counter_eqep.hpp"
#include "trbc/drivers/legacy_eqep.hpp"
#include "trbc/drivers/sysfs_pwm.hpp"
#include "trbc/hal/sysfs.hpp"

namespace trbc::app {

/// The opened drivers (they keep their attributes open for the run).
struct BenchDrivers {
  std::array<drivers::SysfsPwm, 2> esc;
  std::array<drivers::SysfsPwm, 2> servo;
  std::array<std::unique_ptr<hal::QuadCounter>, 2> encoder;

  /// The hardware view for the app, with the backend's I2C bus, clock and stop flag.
  BenchHardware hardware(hal::I2cBus& imu_bus, hal::Clock& clock,
                         const volatile std::sig_atomic_t* stop) {
    BenchHardware hw;
    for (std::size_t i = 0; i < 2; ++i) {
      hw.esc[i] = &esc[i];
      hw.servo[i] = &servo[i];
      hw.encoder[i] = encoder[i].get();
    }
    hw.imu_bus = &imu_bus;
    hw.clock = &clock;
    hw.stop = stop;
    return hw;
  }
};

/// Opens the outputs and counters of `pins` on `sysfs`. `udev_delay`: the drivers' one retry
/// after an export (600 ms on the board; 0 for in-memory trees).
/// \return the drivers, or the first failure naming the output and the file.
inline tiltctl::Result<std::unique_ptr<BenchDrivers>> open_bench_drivers(
    hal::Sysfs& sysfs, const PinConfig& pins,
    std::chrono::milliseconds udev_delay = std::chrono::milliseconds(600)) {
  using Out = tiltctl::Result<std::unique_ptr<BenchDrivers>>;
  auto d = std::make_unique<BenchDrivers>();
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string n = std::to_string(i + 1);
    auto e = drivers::SysfsPwm::open(sysfs, {pins.esc[i].epwmss, pins.esc[i].channel}, udev_delay);
    if (!e.ok())
      return Out::failure(e.status(), "ESC " + n + " (pins.esc_epwmss): " + e.message());
    d->esc[i] = std::move(e.value());
    auto s =
        drivers::SysfsPwm::open(sysfs, {pins.servo[i].epwmss, pins.servo[i].channel}, udev_delay);
    if (!s.ok())
      return Out::failure(s.status(), "servo " + n + " (pins.servo_epwmss): " + s.message());
    d->servo[i] = std::move(s.value());
    if (pins.eqep == EqepDriver::Counter) {
      auto c = drivers::CounterEqep::open(sysfs, pins.encoder[i]);
      if (!c.ok())
        return Out::failure(c.status(), "encoder " + n + " (pins.encoder_devices, eqep = "
                                        "\"counter\"): " + c.message());
      d->encoder[i] = std::make_unique<drivers::CounterEqep>(std::move(c.value()));
    } else {
      auto c = drivers::LegacyEqep::open(sysfs, pins.encoder[i]);
      if (!c.ok())
        return Out::failure(c.status(), "encoder " + n + " (pins.encoder_devices, eqep = "
                                        "\"legacy\"): " + c.message());
      d->encoder[i] = std::make_unique<drivers::LegacyEqep>(std::move(c.value()));
    }
  }
  return Out(std::move(d));
}

}  // namespace trbc::app
