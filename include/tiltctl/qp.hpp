#pragma once

/// \file
/// The qp module: a dense dual active-set QP solver (docs/qp.md).

#include "tiltctl/qp/active_set_solver.hpp"  // IWYU pragma: export
#include "tiltctl/qp/settings.hpp"           // IWYU pragma: export
