#pragma once

/// \file
/// The io module: matrix and QP text files, read with located error messages (matrices also
/// written round-trip exact).

#include "tiltctl/io/matrix_io.hpp"
#include "tiltctl/io/qp_file.hpp"
