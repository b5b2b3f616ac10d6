#pragma once

/// \file
/// The io module: matrix and QP text files (the project's .qp/.qps, and standard QPS), read
/// with located error messages (matrices also written round-trip exact).

#include "tiltctl/io/matrix_io.hpp"
#include "tiltctl/io/mps_qp_file.hpp"
#include "tiltctl/io/qp_file.hpp"
