#pragma once

/// \file
/// The mpc module: condensed delta-u linear MPC (thesis §8.4, appendices A and B;
/// docs/mpc.md). Design time: MpcProblem -> condense() -> CondensedMpc. Run time: Mpc::step.

#include "tiltctl/mpc/condense.hpp"    // IWYU pragma: export
#include "tiltctl/mpc/controller.hpp"  // IWYU pragma: export
#include "tiltctl/mpc/output.hpp"      // IWYU pragma: export
#include "tiltctl/mpc/problem.hpp"     // IWYU pragma: export
