#pragma once

/// \file
/// The io module: text files read with located error messages and written round-trip exact.

#include "tiltctl/io/matrix_io.hpp"
