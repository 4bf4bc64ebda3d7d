// The library's version, from pyproject.toml's [project].version (one place; the definition is
// generated into the build tree from cmake/version.cpp.in).
#pragma once

namespace activeseat {

/// The activeseat version, e.g. "0.1.0". RT-safe (returns a static string).
const char* Version() noexcept;

}  // namespace activeseat
