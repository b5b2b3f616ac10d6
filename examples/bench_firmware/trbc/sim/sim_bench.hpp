#pragma once
/// \file
/// `SimBench`: the whole bench in simulation, at the raw level the board's drivers see. It
/// owns an in-memory sysfs tree with the two EHRPWM modules (ESC and servo module at the
/// configuration's EPWMSS addresses) and the two eQEPs (the configured ABI), an MPU-6050
/// register model, a virtual clock, and the library's nonlinear bench plant
/// (tiltctl::bench::BenchPlant, from the configuration's [plant]) with its state. Each time
/// the clock advances (a sleep of the firmware), the bench
///   1. reads the raw PWM state (duty ns, period ns, enable) and turns it into the physical
///      command: ESC i's thrust from its pulse through the thesis fit (`bench::esc_fit(i)`,
///      pulse in % of the period; a disabled output gives no thrust), servo i's angle command
///      from its pulse through the configured servo map (a disabled servo keeps its last
///      command);
///   2. integrates the plant over the interval with that command held: RK4 with the
///      experiment's `substeps` per Ts (exactly as run_experiment integrates a sample);
///   3. sets the counters from θ1, θ2 (floor quantisation to counts_per_rev, the library's
///      encoder rule, times the configured count sign) and the IMU truth from θ4, θ̇4 (a =
///      g [0, sin θ, cos θ] in the configured axis and sign; the angle and the rate with the
///      seeded noise and biases of [sensors], drawn with the library's sim::Rng).
/// The firmware's drivers and devices run unchanged on top: SysfsPwm and CounterEqep /
/// LegacyEqep over sysfs(), Mpu6050 over imu(), so every conversion path of the board (ns
/// strings, counter integers, register bytes) runs in simulation.
///
/// The stand: the real bench rests on its stand until the thrust lifts it. The simulated one
/// holds its joints at the initial state while the vertical thrust is below
/// `lift_fraction` of the trim's (ESCs disabled or at idle, during ARM), and is released for
/// good at the first interval above it (TRIM). So RUN starts from the experiment's initial
/// state, as the library's simulation does.
///
/// `realtime`: each advance also waits on the wall clock (CLOCK_MONOTONIC, absolute) until
/// the simulated time is due, so a simulated run takes its real duration and can be stopped
/// by a signal from a shell (the wait ends early with EINTR when the stop flag is set).
///
/// make() is design time; the advance is run time (noexcept, no allocation).
#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <ctime>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <tiltctl/bench/parameters.hpp>
#include <tiltctl/bench/plant.hpp>
#include <tiltctl/sim/random.hpp>
#include <tiltctl/sim/rk4.hpp>
#include <tiltctl/sim/sensors.hpp>

#include "trbc/app/config.hpp"
#include "trbc/devices/mpu6050.hpp"
#include "trbc/sim/memory_sysfs.hpp"
#include "trbc/sim/sim_counter.hpp"
#include "trbc/sim/sim_mpu6050.hpp"
#include "trbc/sim/sim_pwm_chip.hpp"
#include "trbc/sim/virtual_clock.hpp"

namespace trbc::sim {

/// How the simulated bench behaves around the plant.
struct SimBenchOptions {
  std::int64_t start_ns = 1'000'000'000;  ///< virtual time at power-up [ns]
  bool stand = true;          ///< hold the joints until the thrust lifts the bench
  double lift_fraction = 0.95;  ///< of the trim's vertical thrust 2 f_h
  bool realtime = false;      ///< pace the virtual clock on the wall clock
  double temperature = 25.0;  ///< [°C] the IMU's temperature reading
};

class SimBench {
 public:
  /// Called after each advance with the time [ns] and the plant state then.
  using Observer = std::function<void(std::int64_t t_ns, const tiltctl::bench::PlantVector<double>&)>;

  SimBench(const SimBench&) = delete;
  SimBench& operator=(const SimBench&) = delete;

  /// Builds the bench of `cfg` (pins, [plant], [initial], [sensors], [imu], [servo], seed).
  /// `stop`: the stop flag the virtual clock checks (app/signals.hpp). Design time.
  static tiltctl::Result<std::unique_ptr<SimBench>> make(
      const app::FirmwareConfig& cfg, const SimBenchOptions& options = {},
      const volatile std::sig_atomic_t* stop = nullptr);

  MemorySysfs& sysfs() noexcept { return fs_; }
  SimMpu6050& imu() noexcept { return imu_; }
  VirtualClock& clock() noexcept { return clock_; }
  SimPwmChip& esc_chip() noexcept { return *esc_chip_; }
  SimPwmChip& servo_chip() noexcept { return *servo_chip_; }
  SimCounter& counter(int i) noexcept { return *counter_[static_cast<std::size_t>(i)]; }
  /// The ESC / servo channel numbers of motor / tilt i on their chips.
  int esc_channel(int i) const noexcept { return cfg_.pins.esc[static_cast<std::size_t>(i)].channel; }
  int servo_channel(int i) const noexcept {
    return cfg_.pins.servo[static_cast<std::size_t>(i)].channel;
  }

  /// The plant state now (absolute; thrust states in N) and its time [ns].
  const tiltctl::bench::PlantVector<double>& state() const noexcept { return x_; }
  std::int64_t time_ns() const noexcept { return t_ns_; }
  /// The command the plant received over the last interval [f1 f2 α1 α2] (N, rad), before
  /// the plant's own limits.
  const tiltctl::bench::BenchCommand<double>& command() const noexcept { return u_; }
  /// True once the thrust lifted the bench off its stand.
  bool released() const noexcept { return released_; }
  /// True when the plant's state stopped being finite (it is then held).
  bool diverged() const noexcept { return diverged_; }
  /// Design time: a function called after every advance (tests record the true state).
  void set_observer(Observer o) { observer_ = std::move(o); }

  /// \realtime Integrates the plant from its time to `to_ns` with the present outputs held,
  /// then updates the sensors (what the virtual clock's hook calls).
  void advance_to(std::int64_t to_ns) noexcept;

  /// \realtime The physical command of the present raw PWM state.
  tiltctl::bench::BenchCommand<double> command_from_outputs() noexcept;

 private:
  SimBench() = default;
  void update_sensors() noexcept;
  void wait_wall(std::int64_t to_ns) noexcept;

  app::FirmwareConfig cfg_;
  SimBenchOptions opt_;
  MemorySysfs fs_;
  std::unique_ptr<SimPwmChip> esc_chip_, servo_chip_;
  std::array<std::unique_ptr<SimCounter>, 2> counter_;
  SimMpu6050 imu_;
  VirtualClock clock_;
  tiltctl::bench::BenchPlant<double> plant_;
  std::array<tiltctl::PwmMap<double>, 2> esc_map_{};
  tiltctl::bench::PlantVector<double> x_ = tiltctl::bench::PlantVector<double>::Zero();
  tiltctl::bench::BenchCommand<double> u_ = tiltctl::bench::BenchCommand<double>::Zero();
  std::int64_t t_ns_ = 0, period_ns_ = 1;
  bool released_ = false, diverged_ = false;
  tiltctl::sim::QuadratureEncoder<double> encoder_;
  tiltctl::sim::NoisyChannel<double> angle4_, rate4_;
  tiltctl::sim::NoisyChannelState<double> angle4_state_, rate4_state_;
  tiltctl::sim::Rng rng_ = tiltctl::sim::make_rng(1);
  std::int64_t wall_base_ns_ = 0;
  const volatile std::sig_atomic_t* stop_ = nullptr;
  Observer observer_;
};

// ---------------------------------------------------------------------------------------------

inline tiltctl::Result<std::unique_ptr<SimBench>> SimBench::make(
    const app::FirmwareConfig& cfg, const SimBenchOptions& options,
    const volatile std::sig_atomic_t* stop) {
  using Out = tiltctl::Result<std::unique_ptr<SimBench>>;
  auto fail = [](const std::string& m) {
    return Out::failure(tiltctl::Status::InvalidArgument, "sim bench: " + m);
  };
  std::unique_ptr<SimBench> b(new SimBench());
  b->cfg_ = cfg;
  b->opt_ = options;
  b->stop_ = stop;
  const auto& e = cfg.experiment;
  b->period_ns_ = cfg.period_ns();
  if (b->period_ns_ <= 0) return fail("Ts must be > 0");
  SimPwmChipConfig esc;
  esc.epwmss = cfg.pins.esc[0].epwmss;
  esc.chip_number = 3;
  esc.log_capacity = 64;  // the drivers' set-up; run-time stores are not logged beyond it
  SimPwmChipConfig servo = esc;
  servo.epwmss = cfg.pins.servo[0].epwmss;
  servo.chip_number = 5;
  auto ec = SimPwmChip::install(b->fs_, esc);
  if (!ec.ok()) return fail(ec.message());
  b->esc_chip_ = std::move(ec.value());
  auto sc = SimPwmChip::install(b->fs_, servo);
  if (!sc.ok()) return fail(sc.message());
  b->servo_chip_ = std::move(sc.value());
  for (std::size_t i = 0; i < 2; ++i) {
    SimCounterConfig c;
    c.device = cfg.pins.encoder[i];
    c.counter_index = static_cast<int>(1 - i);  // probe order differs from the pin order
    c.layout = cfg.pins.eqep == app::EqepDriver::Counter ? CounterLayout::CounterSubsystem
                                                         : CounterLayout::LegacyEqep;
    auto cnt = SimCounter::install(b->fs_, c);
    if (!cnt.ok()) return fail(cnt.message());
    b->counter_[i] = std::move(cnt.value());
    auto fit = tiltctl::bench::esc_fit<double>(static_cast<int>(i));
    if (!fit.ok()) return fail(fit.message());
    b->esc_map_[i] = fit.value();
  }
  b->imu_ = SimMpu6050(static_cast<std::uint8_t>(cfg.imu.address),
                       static_cast<std::uint8_t>(cfg.imu.who_am_i.front()));
  b->plant_ = e.plant;
  b->x_ = e.initial_state;
  b->u_ = tiltctl::bench::BenchCommand<double>::Zero();
  const auto enc = tiltctl::sim::make_quadrature_encoder<double>(e.sensors.encoder_counts_per_rev);
  if (!enc.ok()) return fail(std::string("sensors: ") + enc.message());
  b->encoder_ = enc.value();
  const auto a = tiltctl::sim::make_noisy_channel(e.sensors.theta4_noise, e.sensors.theta4_bias);
  const auto g = tiltctl::sim::make_noisy_channel(e.sensors.gyro_noise, e.sensors.gyro_bias);
  if (!a.ok() || !g.ok()) return fail(std::string("sensors: ") + (a.ok() ? g : a).message());
  b->angle4_ = a.value();
  b->rate4_ = g.value();
  b->rng_ = tiltctl::sim::make_rng(e.seed);
  b->t_ns_ = options.start_ns;
  b->clock_ = VirtualClock(options.start_ns, stop);
  SimBench* self = b.get();
  b->clock_.set_advance_hook(
      [self](std::int64_t, std::int64_t to) noexcept { self->advance_to(to); });
  if (options.realtime) {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    b->wall_base_ns_ = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec -
                       options.start_ns;
  }
  b->update_sensors();
  return Out(std::move(b));
}

inline tiltctl::bench::BenchCommand<double> SimBench::command_from_outputs() noexcept {
  tiltctl::bench::BenchCommand<double> u = u_;
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int ce = esc_channel(i);
    const std::uint64_t period = esc_chip_->period_ns(ce);
    if (esc_chip_->enabled(ce) && period > 0) {
      const double percent = 100.0 * static_cast<double>(esc_chip_->duty_ns(ce)) /
                             static_cast<double>(period);
      u(i) = tiltctl::pwm_output(esc_map_[k], percent);
    } else {
      u(i) = 0.0;  // no pulses: the ESC stops the motor
    }
    const int cs = servo_channel(i);
    if (servo_chip_->enabled(cs)) {
      const double us = static_cast<double>(servo_chip_->duty_ns(cs)) * 1e-3;
      u(2 + i) = (us - cfg_.servo.pulse_at_zero_us[k]) / cfg_.servo.us_per_rad[k];
    }  // no pulses: the servo keeps its last command
  }
  return u;
}

inline void SimBench::advance_to(std::int64_t to_ns) noexcept {
  if (to_ns <= t_ns_) return;
  u_ = command_from_outputs();
  using namespace tiltctl::bench;
  if (opt_.stand && !released_) {
    const double lift = u_(0) * std::cos(u_(2)) + u_(1) * std::cos(u_(3));
    released_ = lift >= opt_.lift_fraction * 2.0 * plant_.p.f_hover;
  } else if (!opt_.stand) {
    released_ = true;
  }
  if (released_ && !diverged_) {
    const BenchCommand<double> u = u_;
    auto rhs = [this, &u](double, const PlantVector<double>& s, PlantVector<double>& ds) noexcept {
      plant_rhs(plant_, s, u, ds);
    };
    std::int64_t t = t_ns_;
    while (t < to_ns) {
      const std::int64_t step = std::min(period_ns_, to_ns - t);
      const int n = step == period_ns_
                        ? cfg_.experiment.substeps
                        : static_cast<int>(std::max<std::int64_t>(
                              1, (cfg_.experiment.substeps * step + period_ns_ - 1) / period_ns_));
      const double h = static_cast<double>(step) / 1e9;
      if (tiltctl::sim::rk4_sample(rhs, static_cast<double>(t) / 1e9, h, n, x_) != n) {
        diverged_ = true;
        break;
      }
      t += step;
    }
  }
  t_ns_ = to_ns;
  update_sensors();
  if (opt_.realtime) wait_wall(to_ns);
  if (observer_) observer_(t_ns_, x_);
}

inline void SimBench::update_sensors() noexcept {
  using namespace tiltctl::bench;
  for (std::size_t i = 0; i < 2; ++i) {
    const double theta = x_(i == 0 ? kPlantTheta1 : kPlantTheta2);
    const std::int64_t k = encoder_.count(theta);
    if (k != tiltctl::sim::QuadratureEncoder<double>::invalid_count)
      counter_[i]->set_position(cfg_.pins.encoder_sign[i] * k);
  }
  const double angle = tiltctl::sim::measure(angle4_, angle4_state_, rng_, x_(kPlantTheta4));
  const double rate = tiltctl::sim::measure(rate4_, rate4_state_, rng_, x_(kPlantTheta4Dot));
  const double s = static_cast<double>(cfg_.imu.sign);
  const double g = devices::mpu6050_g;
  devices::ImuSample truth;
  if (cfg_.imu.axis == 'y') {
    truth.accel[0] = -g * std::sin(s * angle);
    truth.accel[2] = g * std::cos(s * angle);
    truth.gyro[1] = s * rate;
  } else {
    truth.accel[1] = g * std::sin(s * angle);
    truth.accel[2] = g * std::cos(s * angle);
    truth.gyro[0] = s * rate;
  }
  truth.temperature = opt_.temperature;
  imu_.set_truth(truth);
}

inline void SimBench::wait_wall(std::int64_t to_ns) noexcept {
  const std::int64_t wall = wall_base_ns_ + to_ns;
  timespec ts{};
  ts.tv_sec = static_cast<std::time_t>(wall / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(wall % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (stop_ != nullptr && *stop_ != 0) return;  // a signal: wake early, as the board would
  }
}

}  // namespace trbc::sim
