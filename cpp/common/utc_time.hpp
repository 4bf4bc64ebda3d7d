// The current UTC time as an ISO 8601 string, for provenance and log metadata.
#pragma once

#include <string>

namespace activeseat {

/// Now in UTC, ISO 8601 with a Z: "2026-12-13T19:00:00.123Z" with milliseconds (log metadata,
/// event lines), "2026-12-13T19:00:00Z" without (controller-file provenance). Not RT-safe (it
/// allocates).
std::string UtcNowIso(bool milliseconds = true);

}  // namespace activeseat
