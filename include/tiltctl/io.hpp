#pragma once

/// \file
/// The io module: matrix text files (read with located error messages, written round-trip
/// exact). The lead maintains this list as io headers are added.

#include "tiltctl/io/matrix_io.hpp"
