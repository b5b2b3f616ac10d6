// Tilt kinematics of one rotor (docs/model.md §2.1, 2.3, 2.8): the rotor frame is the mount
// frame times the joint rotations, and the derivatives ∂a/∂q = ē × a, ∂d/∂q (pivot offsets)
// equal central differences.

#include <catch2/catch.hpp>

#include <random>

#include <Eigen/Geometry>

#include <tiltctl/dynamics/rotor.hpp>
#include <tiltctl/dynamics/rotor_kinematics.hpp>

namespace {

/// A dual-axis rotor with pivot offsets on both joints and oblique joint axes.
tiltctl::RotorSpec<double> kinematics_test_rotor() {
  auto r = tiltctl::rotor_from_axis(Eigen::Vector3d(0.2, -0.1, 0.03),
                                    Eigen::Vector3d(0.1, 0.2, 1.0), -1)
               .value();
  auto j1 = tiltctl::TiltJoint<double>::about(Eigen::Vector3d(0, 1, 0), -1.0, 1.0);
  j1.origin_offset = Eigen::Vector3d(0.0, 0.0, 0.04);
  auto j2 = tiltctl::TiltJoint<double>::about(Eigen::Vector3d(1, 0.2, 0).normalized(), -1.0, 1.0);
  j2.origin_offset = Eigen::Vector3d(0.01, 0.0, 0.02);
  tiltctl::add_tilt_joint(r, j1);
  tiltctl::add_tilt_joint(r, j2);
  return r;
}

}  // namespace

TEST_CASE("rotor frame = R_mount Rot(e1, q1) Rot(e2, q2); a = R e3; no joints: the mount frame",
          "[dynamics]") {
  const auto r = kinematics_test_rotor();
  tiltctl::RotorKinematics<double> k;
  const double q1 = 0.3, q2 = -0.45;
  tiltctl::rotor_kinematics(r, q1, q2, k);
  const Eigen::Matrix3d R = r.R_mount *
                            Eigen::AngleAxisd(q1, r.joints[0].axis).toRotationMatrix() *
                            Eigen::AngleAxisd(q2, r.joints[1].axis).toRotationMatrix();
  CHECK((k.R - R).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((k.a - R.col(2)).norm() < 1e-15);
  CHECK(k.num_joints == 2);
  CHECK((k.e_bar[0] - r.R_mount * r.joints[0].axis).norm() < 1e-15);
  // d = p + R_{<=1} o_1 + R_{<=2} o_2 (eq 2.3 with pivot offsets).
  const Eigen::Matrix3d R1 = r.R_mount * Eigen::AngleAxisd(q1, r.joints[0].axis).toRotationMatrix();
  CHECK((k.d - (r.position + R1 * r.joints[0].origin_offset + R * r.joints[1].origin_offset))
            .norm() < 1e-15);

  auto fixed = tiltctl::rotor_from_arm(0.7, 0.3, 0.05, 1).value();
  tiltctl::rotor_kinematics(fixed, 0.4, -0.2, k);  // angles of absent joints are ignored
  CHECK((k.R - fixed.R_mount).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((k.d - fixed.position).norm() == 0.0);
  CHECK(k.e_bar[0].isZero(0.0));
  CHECK(k.dd_dq[1].isZero(0.0));
}

TEST_CASE("kinematic derivatives equal central differences", "[dynamics]") {
  const auto r = kinematics_test_rotor();
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  const double h = 1e-6;
  double err_a = 0.0, err_d = 0.0, err_R = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const double q[2] = {u(gen), u(gen)};
    tiltctl::RotorKinematics<double> k, kp, km;
    tiltctl::rotor_kinematics(r, q[0], q[1], k);
    for (int j = 0; j < 2; ++j) {
      double qp[2] = {q[0], q[1]}, qm[2] = {q[0], q[1]};
      qp[j] += h;
      qm[j] -= h;
      tiltctl::rotor_kinematics(r, qp[0], qp[1], kp);
      tiltctl::rotor_kinematics(r, qm[0], qm[1], km);
      const auto js = static_cast<std::size_t>(j);
      const Eigen::Vector3d da = (kp.a - km.a) / (2 * h), dd = (kp.d - km.d) / (2 * h);
      const Eigen::Matrix3d dR = (kp.R - km.R) / (2 * h);
      Eigen::Matrix3d e_skew;
      e_skew << 0, -k.e_bar[js].z(), k.e_bar[js].y(), k.e_bar[js].z(), 0, -k.e_bar[js].x(),
          -k.e_bar[js].y(), k.e_bar[js].x(), 0;
      err_a = std::max(err_a, (k.e_bar[js].cross(k.a) - da).norm());
      err_d = std::max(err_d, (k.dd_dq[js] - dd).norm());
      err_R = std::max(err_R, (e_skew * k.R - dR).cwiseAbs().maxCoeff());
    }
  }
  CHECK(err_a < 1e-9);
  CHECK(err_d < 1e-9);
  CHECK(err_R < 1e-9);
}
