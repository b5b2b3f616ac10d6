// The run-time dynamics (kinematics, wrench, effectiveness, Jacobians, rigid body, actuators,
// tilt coupling, PWM maps) allocate nothing, in double and float.

#include <catch2/catch.hpp>

#include <tiltctl/dynamics.hpp>

#include "tiltctl_test/no_allocation.hpp"

TEMPLATE_TEST_CASE("dynamics run-time functions do not allocate", "[runtime][dynamics]", float,
                   double) {
  using S = TestType;
  const auto quad = tiltctl::make_dual_axis_quad<S>();
  const auto tri = tiltctl::make_tail_tilt_tricopter<S>();
  REQUIRE(quad.ok());
  REQUIRE(tri.ok());
  tiltctl::RotorState<S, 4> s;
  s.Omega.setConstant(S(400));
  s.Omega_dot.setConstant(S(50));
  s.q.setConstant(S(0.1));
  s.q_dot.setConstant(S(0.3));
  tiltctl::RotorState<S, 3> s3;
  s3.Omega.setConstant(S(400));
  const tiltctl::Vector<S, 3> omega(S(0.1), S(-0.2), S(0.3));
  tiltctl::Vector<S, 6> w;
  tiltctl::Matrix<S, 6, 4> B;
  tiltctl::WrenchJacobians<S, 4> J;
  tiltctl::WrenchJacobians<S, 3> J3;
  tiltctl::RotorKinematics<S> k;
  tiltctl::RigidBodyState<S> x;
  tiltctl::RigidBodyDerivative<S> xdot;
  auto joint = quad.value().rotors[0].joints[0];
  joint.servo = tiltctl::ServoModel<S>::second_order(S(5.36), S(0.76));
  const auto servo = tiltctl::discretize_tilt_servo(joint, S(0.02));
  REQUIRE(servo.ok());
  tiltctl::TiltServoState<S> ss;
  auto hex_rotors = tiltctl::make_fixed_hexa<S>().value().rotors;
  for (auto& r : hex_rotors) {  // one actuator driving all six joints
    auto j = tiltctl::TiltJoint<S>::about(tiltctl::Vector<S, 3>::UnitX(), S(-0.5), S(0.5));
    j.actuator = 0;
    tiltctl::add_tilt_joint(r, j);
  }
  const auto hex = tiltctl::make_vehicle(S(2), tiltctl::Matrix<S, 3, 3>::Identity().eval(), hex_rotors);
  REQUIRE(hex.ok());
  const auto coupling = tiltctl::make_tilt_actuator_map(hex.value());
  REQUIRE(coupling.ok());
  tiltctl::Vector<S, 12> s_act = tiltctl::Vector<S, 12>::Zero();
  tiltctl::Matrix<S, 6, 2> q_hex;
  const auto pwm = tiltctl::make_pwm_map(S(0.000459), S(0.036316), S(-0.944062), S(30), S(51));
  REQUIRE(pwm.ok());
  S Om = S(300);
  int ok = 0;
  tiltctl_test::NoAllocationScope guard;
  for (int n = 0; n < 10; ++n) {
    tiltctl::rotor_kinematics(quad.value().rotors[0], S(0.1), S(0.2), k);
    ok += tiltctl::rotor_wrench(quad.value(), tiltctl::WrenchTerms{}, s, omega, w) ==
          tiltctl::Status::Ok;
    tiltctl::effectiveness(quad.value(), s.q, B);
    ok += tiltctl::wrench_jacobians(quad.value(), tiltctl::WrenchTerms{}, s, omega, J) ==
          tiltctl::Status::Ok;
    ok += tiltctl::wrench_jacobians(tri.value(), tiltctl::WrenchTerms{}, s3, omega, J3) ==
          tiltctl::Status::Ok;
    ok += tiltctl::rigid_body_derivatives(quad.value(), x, w, xdot) == tiltctl::Status::Ok;
    x.omega_B = omega;
    const tiltctl::Vector<S, 3> H = tiltctl::rotor_angular_momentum(quad.value(), s);
    ok += H.allFinite() ? 1 : 0;
    ok += tiltctl::tilt_servo_step(servo.value(), ss, S(0.3)) ? 1 : 0;
    Om = tiltctl::motor_step(quad.value().rotors[0], Om, S(500), S(0.02));
    ok += tiltctl::motor_speed_rate(quad.value().rotors[0], Om, S(500)) > S(0) ? 1 : 0;
    s_act(0) = S(0.7);
    ok += tiltctl::clamp_tilt_actuators(coupling.value(), s_act) ? 1 : 0;
    tiltctl::joint_angles_from_actuators(coupling.value(), s_act, q_hex);
    tiltctl::actuators_from_joint_angles(coupling.value(), q_hex, s_act);
    bool saturated = true;
    const S pulse = tiltctl::pwm_command(pwm.value(), S(1.7), &saturated);
    ok += !saturated && tiltctl::pwm_output(pwm.value(), pulse) > S(1.6) ? 1 : 0;
  }
  s.q(0, 0) = std::numeric_limits<S>::quiet_NaN();  // the refusal paths too
  tiltctl::rotor_wrench(quad.value(), tiltctl::WrenchTerms{}, s, omega, w);
  tiltctl::wrench_jacobians(quad.value(), tiltctl::WrenchTerms{}, s, omega, J);
  REQUIRE(guard.release() == 0);
  CHECK(ok == 90);
}
