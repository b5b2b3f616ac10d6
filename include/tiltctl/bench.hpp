#pragma once

/// \file
/// bench: the TRBC test bench of thesis ch. IV–VIII — parameter sets, linear and decoupled
/// models, the nonlinear plant, and the controllers of ch. VII and VIII.

#include "tiltctl/bench/linear_models.hpp"
#include "tiltctl/bench/parameters.hpp"
#include "tiltctl/bench/plant.hpp"
