#pragma once

/// \file
/// sim: fixed-step integration for closed-loop simulation (RK4 with sub-steps per control
/// sample).

#include "tiltctl/sim/rk4.hpp"
