#pragma once

/// \file
/// core: Result/Status, Eigen aliases, state-space models, ZOH discretisation and the
/// controllability/observability tests.

#include "tiltctl/core/c2d.hpp"
#include "tiltctl/core/controllability.hpp"
#include "tiltctl/core/result.hpp"
#include "tiltctl/core/state_space.hpp"
#include "tiltctl/core/status.hpp"
#include "tiltctl/core/types.hpp"
#include "tiltctl/version.hpp"
