// Built with -fno-exceptions -fno-rtti: the whole API must compile and work without them.
// Designs every controller of the library, then runs each run-time step once; builds a
// vehicle, trims, linearises and allocates; designs and steps an MPC.

#include <cstdio>

#include <unistd.h>

#include <tiltctl/tiltctl.hpp>

int main() {
  Eigen::Matrix2d Ac;
  Ac << 0.0, 1.0, -37.0321, -2.6471;
  Eigen::Matrix2d Bc;
  Bc << 0.0, 0.0, 12.0321, -12.0321;
  const auto d = tiltctl::c2d_zoh(Ac, Bc, 0.02);
  if (!d.ok()) return 1;
  const auto lqr = tiltctl::design_lqr(d.value().A, d.value().B,
                                       Eigen::Vector2d(1.6, 0.3).asDiagonal().toDenseMatrix(),
                                       Eigen::Matrix2d::Identity() * 0.2);
  const Eigen::Matrix<double, 1, 2> C(1.0, 0.0);
  const auto servo = tiltctl::design_servo_lqt(Ac, Bc, C, Eigen::Matrix3d::Identity(),
                                               Eigen::Matrix2d::Identity(), 0.02);
  const auto lqe = tiltctl::design_lqe(d.value().A, C, Eigen::Matrix2d::Identity(),
                                       Eigen::Matrix<double, 1, 1>::Identity());
  if (!lqr.ok() || !servo.ok() || !lqe.ok()) return 2;
  if (!tiltctl::is_stabilizable(d.value().A, d.value().B, tiltctl::TimeDomain::Discrete)) return 3;

  const auto law = tiltctl::make_lqr_law<2, 2>(lqr.value().K);
  const auto slaw = tiltctl::make_servo_law<2, 2, 1>(servo.value().K_i, servo.value().K_x, C, 0.02);
  const auto obs = tiltctl::make_observer<2, 2, 1>(d.value().A, d.value().B, C, lqe.value().L,
                                                   lqe.value().L_filter);
  if (!law.ok() || !slaw.ok() || !obs.ok()) return 4;
  Eigen::Vector2d x(0.1, 0.0), u;
  tiltctl::ServoState<double, 1> ss;
  tiltctl::ObserverState<double, 2> os;
  if (tiltctl::lqr_step(law.value(), x, Eigen::Vector2d::Zero().eval(), u) != tiltctl::Status::Ok)
    return 5;
  if (tiltctl::servo_step(slaw.value(), ss, x, Eigen::Matrix<double, 1, 1>(0.1), u) !=
      tiltctl::Status::Ok)
    return 6;
  if (tiltctl::observer_step(obs.value(), os, u, Eigen::Matrix<double, 1, 1>(0.1)) !=
      tiltctl::Status::Ok)
    return 7;
  tiltctl::ObserverState<double, 2> fs;
  if (tiltctl::observer_correct(obs.value(), fs, Eigen::Matrix<double, 1, 1>(0.1)) !=
          tiltctl::Status::Ok ||
      tiltctl::observer_predict(obs.value(), fs, u) != tiltctl::Status::Ok)
    return 11;
  // Pole placement: state feedback, observer by duality, Ackermann.
  const Eigen::Vector2cd poles(std::complex<double>(0.9, 0.05), std::complex<double>(0.9, -0.05));
  // (the two rotor columns of B are dependent: place refuses B itself, so use one of them)
  const auto Kp = tiltctl::place(d.value().A, Eigen::Vector2d(d.value().B.col(0)), poles);
  const auto Lp = tiltctl::observer_gain_by_place(d.value().A, C, poles);
  const auto Ka = tiltctl::place_ackermann(d.value().A, Eigen::Vector2d(d.value().B.col(0)), poles);
  if (!Kp.ok() || !Lp.ok() || !Ka.ok()) {
    std::printf("place: %s | %s | %s\n", Kp.message(), Lp.message(), Ka.message());
    return 12;
  }
  // float designs
  const auto lqr_f =
      tiltctl::design_lqr(d.value().A.cast<float>().eval(), d.value().B.cast<float>().eval(),
                          Eigen::Matrix2f::Identity().eval(), Eigen::Matrix2f::Identity().eval());
  if (!lqr_f.ok()) return 13;
  // Files: write and read back (a temporary file; removed after).
  char path[] = "/tmp/tiltctl_no_exceptions_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return 14;
  close(fd);
  const auto written = tiltctl::io::write_matrix(path, lqr.value().K, "K");
  const auto read = tiltctl::io::read_matrix(path, 2, 2);
  std::remove(path);
  if (!written.ok() || !read.ok() || read.value() != lqr.value().K) return 15;
  // The bundled QP: setup once, then a warm-started solve and an infeasible one.
  tiltctl::qp::ActiveSetSolver<double, 2, 1> qp;
  const Eigen::Matrix<double, 1, 2> Aqp(1.0, 1.0);
  if (qp.setup(Eigen::Matrix2d::Identity(), Aqp) != tiltctl::Status::Ok) return 16;
  const Eigen::Vector2d f(-1.0, -1.0), lb(-10.0, -10.0), ub(10.0, 10.0);
  if (qp.solve(f, lb, ub, Eigen::Matrix<double, 1, 1>(-1.0), Eigen::Matrix<double, 1, 1>(1.0)) !=
      tiltctl::Status::Ok)
    return 17;
  if (qp.solve(f, lb, ub, Eigen::Matrix<double, 1, 1>(30.0), Eigen::Matrix<double, 1, 1>(40.0)) !=
      tiltctl::Status::Infeasible)
    return 18;
  // Text files: a parse error is a value too.
  const auto M = tiltctl::io::parse_matrix("1 2\n3 x\n", "gains.txt");
  if (M.ok() || M.status() != tiltctl::Status::InvalidArgument) return 9;
  const auto gains_text = tiltctl::io::format_matrix(lqr.value().K, "attitude LQR");
  const auto back = tiltctl::io::parse_matrix(gains_text, "K.txt", 2, 2);
  if (!back.ok() || back.value() != lqr.value().K) return 10;
  // Dynamics: a vehicle, its hover trim and linearisation, the wrench and an allocation.
  const auto ryll = tiltctl::make_ryll_quad();
  if (!ryll.ok()) return 19;
  const auto trim = tiltctl::hover_trim(ryll.value());
  if (!trim.ok() || !trim.value().feasible) return 20;
  const auto lin = tiltctl::linearize_hover(ryll.value(), trim.value());
  if (!lin.ok() || lin.value().A.rows() != 12) return 21;
  tiltctl::RotorState<double, 4> rs;
  rs.Omega = trim.value().Omega;
  rs.q = trim.value().q;
  Eigen::Matrix<double, 6, 1> w;
  if (tiltctl::rotor_wrench(ryll.value(), tiltctl::WrenchTerms{}, rs, Eigen::Vector3d::Zero().eval(),
                            w) != tiltctl::Status::Ok)
    return 22;
  const auto allocator = tiltctl::make_priority_allocator(ryll.value());
  if (!allocator.ok()) return 23;
  auto alloc_ws = tiltctl::make_priority_workspace(allocator.value());
  tiltctl::PriorityAllocation<double, 4> alloc;
  if (!alloc_ws.ok() || tiltctl::allocate(allocator.value(), alloc_ws.value(), w, trim.value().f,
                                          rs.q, alloc) != tiltctl::Status::Ok)
    return 23;
  const auto coupling = tiltctl::make_tilt_actuator_map(ryll.value());
  if (!coupling.ok() || coupling.value().num_actuators != 4) return 24;
  const auto bad_vehicle = tiltctl::make_vehicle(-1.0, Eigen::Matrix3d::Identity().eval(),
                                                 ryll.value().rotors);
  if (bad_vehicle.ok()) return 25;
  // The condensed MPC: design, then one run-time step.
  tiltctl::mpc::MpcProblem<double> mp;
  mp.A = Eigen::Matrix2d(Eigen::Matrix2d::Identity());
  mp.A(0, 1) = 0.02;
  mp.B = Eigen::Vector2d(0.0002, 0.02);
  mp.C = Eigen::RowVector2d(1.0, 0.0);
  mp.Q = Eigen::Matrix<double, 1, 1>::Identity();
  mp.R = Eigen::Matrix<double, 1, 1>::Identity() * 0.1;
  mp.Nx = 10;
  mp.Nu = 3;
  mp.u_min = Eigen::Matrix<double, 1, 1>(-1.0);
  mp.u_max = Eigen::Matrix<double, 1, 1>(1.0);
  tiltctl::mpc::Mpc<double, 2, 1, 1, 3, 3> mpc;
  if (!mpc.setup(mp).ok()) return 26;
  if (mpc.step(Eigen::Vector2d(0.1, 0.0), Eigen::Matrix<double, 1, 1>(0.0),
               Eigen::Matrix<double, 1, 1>(0.0)) != tiltctl::Status::Ok ||
      mpc.output().fallback)
    return 27;
  // The §8.5.2 bench experiment, briefly, and a refused one.
  tiltctl::bench::ExperimentSpec experiment;
  experiment.duration = 0.2;
  experiment.theta2_reference = {{0.0, 0.35}};
  const auto run = tiltctl::bench::run_experiment(experiment);
  if (!run.ok() || run.value().metrics.samples != 10 || run.value().metrics.qp_failures != 0)
    return 28;
  experiment.Ts = -1;
  if (tiltctl::bench::run_experiment(experiment).ok()) return 29;
  // A refusal travels as a value, not an exception.
  const auto bad =
      tiltctl::solve_dare(Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero(),
                          Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>::Identity());
  if (bad.ok() || bad.status() != tiltctl::Status::NotStabilizable) return 8;
  std::printf("no-exceptions build: %s; K = [%.4f %.4f]\n", tiltctl::to_string(bad.status()),
              lqr.value().K(0, 0), lqr.value().K(0, 1));
  return 0;
}
