// Refusing work that cannot fit in memory up front, with the estimate, rather
// than failing (or swapping) half way (docs/design.md, "Bad input").
#pragma once

#include <cstddef>
#include <string>

namespace pmlab {

// MemAvailable from /proc/meminfo; when that cannot be read, the physical
// memory (sysconf); when neither is known, SIZE_MAX (nothing is refused).
size_t available_memory_bytes();

// Throws InputError when bytes_needed exceeds available_memory_bytes():
//   "<what> needs about 80.0 GB (<detail>), 3.1 GB available"
// e.g. what = "--photons 2000000000", detail = "40 B per photon + 0 B index".
void check_memory(size_t bytes_needed, const std::string& what, const std::string& detail = "");

// "80.0 GB", "512 B": bytes in decimal units, three significant figures.
std::string format_bytes(double bytes);

// n * per_item, saturating at SIZE_MAX instead of wrapping.
size_t saturating_bytes(size_t n, size_t per_item);

}  // namespace pmlab
