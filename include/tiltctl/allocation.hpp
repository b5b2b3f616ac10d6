#pragma once

/// \file
/// Umbrella header of the allocation module: prioritised (lexicographic) control allocation
/// of a wrench demand to thrusts and tilt actuators, and the fixed-rotor fast path (pseudo-inverse
/// plus PX4-style desaturation) (docs/allocation.md).

#include "tiltctl/allocation/allocation_report.hpp"
#include "tiltctl/allocation/desaturation.hpp"
#include "tiltctl/allocation/priority_allocate.hpp"
#include "tiltctl/allocation/priority_allocator.hpp"
#include "tiltctl/allocation/priority_settings.hpp"
#include "tiltctl/allocation/priority_workspace.hpp"
