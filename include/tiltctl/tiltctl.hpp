#pragma once

/// \file
/// tiltctl: dynamics and control of multicopters whose rotors tilt. Includes every module.

#include "tiltctl/allocation.hpp"
#include "tiltctl/bench.hpp"
#include "tiltctl/control.hpp"
#include "tiltctl/core.hpp"
#include "tiltctl/dynamics.hpp"
#include "tiltctl/io.hpp"
#include "tiltctl/mpc.hpp"
#include "tiltctl/qp.hpp"
#include "tiltctl/sim.hpp"
