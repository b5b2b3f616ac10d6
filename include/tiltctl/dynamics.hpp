#pragma once

/// \file
/// dynamics: vehicle description (rotors, tilt joints), example vehicles, tilt kinematics,
/// rotor wrench and effectiveness, analytic wrench Jacobians, rigid-body derivatives, actuator
/// models, PWM maps and tilt-actuator coupling, hover trim, linearisation, allocation and the FRD/NED
/// adapters (docs/model.md §2–3).

#include "tiltctl/dynamics/actuators.hpp"
#include "tiltctl/dynamics/example_vehicles.hpp"
#include "tiltctl/dynamics/frames.hpp"
#include "tiltctl/dynamics/hover_trim.hpp"
#include "tiltctl/dynamics/linearize.hpp"
#include "tiltctl/dynamics/linearize_trim.hpp"
#include "tiltctl/dynamics/pwm_map.hpp"
#include "tiltctl/dynamics/rigid_body.hpp"
#include "tiltctl/dynamics/rotor.hpp"
#include "tiltctl/dynamics/rotor_kinematics.hpp"
#include "tiltctl/dynamics/servo_model.hpp"
#include "tiltctl/dynamics/tilt_coupling.hpp"
#include "tiltctl/dynamics/tilt_joint.hpp"
#include "tiltctl/dynamics/trim.hpp"
#include "tiltctl/dynamics/vehicle.hpp"
#include "tiltctl/dynamics/wrench.hpp"
#include "tiltctl/dynamics/wrench_jacobians.hpp"
