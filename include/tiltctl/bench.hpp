#pragma once

/// \file
/// bench: the TRBC test bench of thesis ch. IV–VIII — parameter sets, linear and decoupled
/// models, the nonlinear plant, the controllers of ch. VII and VIII, experiments on the
/// simulated bench and the robustness sweep (docs/bench.md).

#include "tiltctl/bench/decoupled_controller.hpp"
#include "tiltctl/bench/experiment.hpp"
#include "tiltctl/bench/linear_models.hpp"
#include "tiltctl/bench/lqt_controllers.hpp"
#include "tiltctl/bench/measurement.hpp"
#include "tiltctl/bench/parameters.hpp"
#include "tiltctl/bench/plant.hpp"
#include "tiltctl/bench/robustness.hpp"
#include "tiltctl/bench/run_experiment.hpp"
