#pragma once

/// \file
/// control: DARE, LQR, LQT servomechanism, LQE, pole placement (design time) and the LQR,
/// servo and observer steps (run time).

#include "tiltctl/control/dare.hpp"
#include "tiltctl/control/lqe.hpp"
#include "tiltctl/control/lqr.hpp"
#include "tiltctl/control/lqr_law.hpp"
#include "tiltctl/control/observer.hpp"
#include "tiltctl/control/place.hpp"
#include "tiltctl/control/servo_law.hpp"
#include "tiltctl/control/servo_lqt.hpp"
