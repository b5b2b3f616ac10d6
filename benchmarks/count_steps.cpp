// count_steps STEP K: designs the bench controllers, records the §8.5.2 closed loop
// (trbc_scenario.hpp), then makes exactly K calls of one run-time step on the recorded inputs
// and exits. Everything before the K calls does the same work whatever K is, so the difference
// of the instructions executed by a run with 2K calls and one with K calls, divided by K, is
// the instructions per call (scripts/instruction-counts.sh: callgrind natively, qemu-arm's
// execution log for the armhf build). No Google Benchmark, no timing: it builds for any target.
//
// The K calls cycle through the 1000 recorded samples, restarting from the run-time state the
// scenario had at sample 0 every 1000 calls, so each cycle repeats the closed loop exactly;
// `*_refchange` steps cycle through samples 500–519 instead (the 20 steps after the θ1
// reference step, on which the QP iterates), from the state at sample 500. trbc_step_worst
// repeats the one sample with the most QP iterations, restoring its state before every call;
// trbc_copy_worst does only the restoring, so the difference of the two is that step alone.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <tiltctl/bench/decoupled_controller.hpp>

#include "trbc_scenario.hpp"

namespace {

namespace tb = tiltctl::bench;
using tiltctl_bench::kSamples;
using tiltctl_bench::kTheta1StepSample;

constexpr int kRefChangeSteps = 20;

// Written after every call, so that no call can be optimised away.
volatile double g_sink = 0;

template <class Scalar>
struct Recording {
  tb::DecoupledController<Scalar> ctrl;
  std::unique_ptr<tb::DecoupledWorkspace<Scalar>> ws_start, ws_refchange;
  std::vector<tb::BenchMeasurement<Scalar>> m;
  std::vector<tb::BenchReference<Scalar>> r;
  // The inputs of the controller's parts at each sample, as decoupled_step formed them.
  std::vector<tiltctl::Vector<Scalar, 6>> y_obs;
  std::vector<tiltctl::Vector<Scalar, 4>> u_pert;
  std::vector<tiltctl::VectorX<Scalar>> x_mpc;
  std::vector<tiltctl::Vector<Scalar, 2>> alpha_prev;
  std::vector<int> qp_iterations;
};

// Designs the decoupled controller with the §8.5.2 defaults and runs the scenario once.
template <class Scalar>
bool record(tb::StateSource source, Recording<Scalar>& rec) {
  tb::DecoupledDesign w;
  w.state = source;
  const auto c = tb::design_decoupled_controller<Scalar>(tb::identified_parameters<double>(), w);
  if (!c.ok()) return false;
  auto ws = tb::make_decoupled_workspace(c.value());
  if (!ws.ok()) return false;
  rec.ctrl = c.value();
  rec.ws_start = std::make_unique<tb::DecoupledWorkspace<Scalar>>(ws.value());
  tb::DecoupledWorkspace<Scalar>& work = ws.value();
  const auto plant = tiltctl_bench::scenario_plant();
  tb::PlantVector<double> x = tb::hover_state(plant);
  for (int k = 0; k < kSamples; ++k) {
    if (k == kTheta1StepSample)
      rec.ws_refchange = std::make_unique<tb::DecoupledWorkspace<Scalar>>(work);
    const auto m = tiltctl_bench::exact_measurement<Scalar>(x);
    const auto r = tiltctl_bench::scenario_reference<Scalar>(k);
    rec.m.push_back(m);
    rec.r.push_back(r);
    rec.alpha_prev.push_back(work.alpha_prev);
    const tb::ControlReport<Scalar> rep = tb::decoupled_step(rec.ctrl, work, m, r);
    tiltctl::Vector<Scalar, 6> y;
    y << m.y(tb::kTheta4), m.y(tb::kTheta4Dot), m.y(tb::kTheta1), m.y(tb::kTheta1Dot),
        m.y(tb::kTheta2), m.y(tb::kTheta2Dot);
    rec.y_obs.push_back(y);
    tiltctl::Vector<Scalar, 4> up;
    up << rep.u(0) - rec.ctrl.attitude.f_hover, rep.u(1) - rec.ctrl.attitude.f_hover, rep.u(2),
        rep.u(3);
    rec.u_pert.push_back(up);
    rec.x_mpc.push_back(work.x_mpc);
    rec.qp_iterations.push_back(rep.qp_iterations);
    if (!tiltctl_bench::advance_plant(plant, k, rep.u.template cast<double>(), x)) return false;
  }
  return true;
}

// K calls of the full decoupled step over samples [first, first + n), restarting from `start`.
template <class Scalar>
void run_trbc(const Recording<Scalar>& rec, const tb::DecoupledWorkspace<Scalar>& start, int first,
              int n, long K) {
  tb::DecoupledWorkspace<Scalar> ws = start;
  for (long i = 0; i < K; ++i) {
    const int k = first + static_cast<int>(i % n);
    if (k == first && i > 0) ws = start;
    const tb::ControlReport<Scalar> rep = tb::decoupled_step(
        rec.ctrl, ws, rec.m[static_cast<std::size_t>(k)], rec.r[static_cast<std::size_t>(k)]);
    g_sink = static_cast<double>(rep.u(2));
  }
}

// K calls of the full decoupled step at the sample with the most QP iterations, each from the
// state before it (`step` false: only the restoring of that state).
void run_trbc_worst(const Recording<double>& rec, bool step, long K) {
  const auto worst =
      static_cast<int>(std::max_element(rec.qp_iterations.begin(), rec.qp_iterations.end()) -
                       rec.qp_iterations.begin());
  auto at = std::make_unique<tb::DecoupledWorkspace<double>>(*rec.ws_start);
  for (int k = 0; k < worst; ++k)  // the closed loop replayed up to that sample
    tb::decoupled_step(rec.ctrl, *at, rec.m[static_cast<std::size_t>(k)],
                       rec.r[static_cast<std::size_t>(k)]);
  const auto w = static_cast<std::size_t>(worst);
  auto ws = std::make_unique<tb::DecoupledWorkspace<double>>(*at);
  for (long i = 0; i < K; ++i) {
    *ws = *at;
    if (step)
      g_sink = tb::decoupled_step(rec.ctrl, *ws, rec.m[w], rec.r[w]).u(2);
    else
      g_sink = ws->alpha_prev(0);
  }
  if (K > 0 && step) {
    std::fprintf(stderr, "count_steps: sample %d, %d QP iterations\n", worst, rec.qp_iterations[w]);
  }
}

// K calls of the lateral MPC alone on the inputs it had in the closed loop.
void run_mpc(const Recording<double>& rec, bool cold, long K) {
  tiltctl::mpc::Mpc<double> mpc = rec.ws_start->mpc;
  for (long i = 0; i < K; ++i) {
    const auto k = static_cast<std::size_t>(i % kSamples);
    if (k == 0 && i > 0) mpc = rec.ws_start->mpc;
    if (cold) mpc.reset_working_set();
    mpc.step(rec.x_mpc[k], rec.alpha_prev[k], tiltctl::Vector<double, 2>(rec.r[k].theta1, 0.0));
    g_sink = mpc.output().u(0);
  }
}

// K calls of the 10-state observer (4 inputs, 6 measurements) on its closed-loop inputs.
void run_observer(const Recording<double>& rec, bool filter, long K) {
  tiltctl::ObserverState<double, 10> s = rec.ws_start->observer;
  for (long i = 0; i < K; ++i) {
    const auto k = static_cast<std::size_t>(i % kSamples);
    if (k == 0 && i > 0) s = rec.ws_start->observer;
    if (filter) {
      tiltctl::observer_correct(rec.ctrl.observer, s, rec.y_obs[k]);
      tiltctl::observer_predict(rec.ctrl.observer, s, rec.u_pert[k]);
    } else {
      tiltctl::observer_step(rec.ctrl.observer, s, rec.u_pert[k], rec.y_obs[k]);
    }
    g_sink = s.x_pred(0);
  }
}

// K calls of the attitude LQR law (2 states, 2 inputs) and of the altitude LQT servo law.
void run_laws(const Recording<double>& rec, bool servo, long K) {
  tiltctl::ServoState<double, 1> s = rec.ws_start->altitude;
  tiltctl::Vector<double, 2> u;
  for (long i = 0; i < K; ++i) {
    const auto k = static_cast<std::size_t>(i % kSamples);
    const auto& y = rec.y_obs[k];
    if (servo) {
      if (k == 0 && i > 0) s = rec.ws_start->altitude;
      tiltctl::servo_step(rec.ctrl.altitude, s, tiltctl::Vector<double, 2>(y(4), y(5)),
                          tiltctl::Vector<double, 1>(rec.r[k].theta2), u);
    } else {
      tiltctl::lqr_step(rec.ctrl.attitude.law, tiltctl::Vector<double, 2>(y(0), y(1)),
                        tiltctl::Vector<double, 2>::Zero(), u);
    }
    g_sink = u(0);
  }
}

struct StepInfo {
  const char* name;
  const char* what;
};
constexpr StepInfo kSteps[] = {
    {"trbc_step", "full decoupled step (observer filter form, attitude LQR, altitude LQT, MPC)"},
    {"trbc_step_refchange", "trbc_step over the 20 samples after the θ1 reference step"},
    {"trbc_step_worst", "trbc_step at the sample with the most QP iterations (minus the copy)"},
    {"trbc_copy_worst", "restoring the state of trbc_step_worst alone (subtracted from it)"},
    {"trbc_step_predictor", "trbc_step with the observer in predictor form (eq 8.18)"},
    {"trbc_step_float", "trbc_step in float"},
    {"mpc_warm", "lateral MPC step alone (Nx = 18, Nu = 6; 12 QP variables), warm start"},
    {"mpc_cold", "lateral MPC step alone, working set emptied before each step"},
    {"observer_filter", "observer_correct + observer_predict (10 states, 4 inputs, 6 outputs)"},
    {"observer_predictor", "observer_step (predictor form, same observer)"},
    {"lqr_law", "lqr_step of the attitude LQR (2 states, 2 inputs)"},
    {"servo_law", "servo_step of the altitude LQT (2 states, 2 inputs, 1 output)"},
};

int usage() {
  std::fprintf(stderr, "usage: count_steps STEP K\n  STEP is one of:\n");
  for (const auto& s : kSteps) std::fprintf(stderr, "    %-20s %s\n", s.name, s.what);
  std::fprintf(stderr, "  count_steps --list prints the names\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--list") == 0) {
    for (const auto& s : kSteps) std::printf("%s\n", s.name);
    return 0;
  }
  if (argc != 3) return usage();
  const std::string step = argv[1];
  char* end = nullptr;
  const long K = std::strtol(argv[2], &end, 10);
  if (end == argv[2] || *end != '\0' || K < 0) return usage();

  const tb::StateSource source = step == "trbc_step_predictor" ? tb::StateSource::ObserverPredictor
                                                               : tb::StateSource::Observer;
  if (step == "trbc_step_float") {
    auto rec = std::make_unique<Recording<float>>();
    if (!record(source, *rec)) {
      std::fprintf(stderr, "count_steps: the design or the scenario failed\n");
      return 1;
    }
    run_trbc(*rec, *rec->ws_start, 0, kSamples, K);
    return 0;
  }
  auto rec = std::make_unique<Recording<double>>();
  if (!record(source, *rec)) {
    std::fprintf(stderr, "count_steps: the design or the scenario failed\n");
    return 1;
  }
  if (step == "trbc_step" || step == "trbc_step_predictor") {
    run_trbc(*rec, *rec->ws_start, 0, kSamples, K);
  } else if (step == "trbc_step_refchange") {
    run_trbc(*rec, *rec->ws_refchange, kTheta1StepSample, kRefChangeSteps, K);
  } else if (step == "trbc_step_worst" || step == "trbc_copy_worst") {
    run_trbc_worst(*rec, step == "trbc_step_worst", K);
  } else if (step == "mpc_warm" || step == "mpc_cold") {
    run_mpc(*rec, step == "mpc_cold", K);
  } else if (step == "observer_filter" || step == "observer_predictor") {
    run_observer(*rec, step == "observer_filter", K);
  } else if (step == "lqr_law" || step == "servo_law") {
    run_laws(*rec, step == "servo_law", K);
  } else {
    return usage();
  }
  return 0;
}
