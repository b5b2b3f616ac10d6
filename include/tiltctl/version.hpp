#pragma once

/// \file
/// The library version: the single source of truth, parsed by CMakeLists.txt.

#define TILTCTL_VERSION_MAJOR 0
#define TILTCTL_VERSION_MINOR 1
#define TILTCTL_VERSION_PATCH 0
#define TILTCTL_VERSION_STRING "0.1.0"

namespace tiltctl {
/// The version this header belongs to, as "major.minor.patch".
inline constexpr const char* version_string() noexcept { return TILTCTL_VERSION_STRING; }
}  // namespace tiltctl
