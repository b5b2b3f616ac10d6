#pragma once

/// \file
/// sim: closed-loop simulation building blocks: fixed-step integration (RK4 with sub-steps per
/// control sample), a deterministic random generator, sensor and actuator models, and metrics
/// of the resulting traces (docs/sim.md).

#include "tiltctl/sim/actuators.hpp"
#include "tiltctl/sim/closed_loop.hpp"
#include "tiltctl/sim/metrics.hpp"
#include "tiltctl/sim/random.hpp"
#include "tiltctl/sim/rk4.hpp"
#include "tiltctl/sim/sensors.hpp"
