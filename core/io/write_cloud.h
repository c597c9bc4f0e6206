#pragma once
// An oriented cloud as ASCII PLY (x y z nx ny nz crease), for inspection in any viewer.

#include <string>

#include "types/clouds.h"

namespace meshoffset {

std::string cloud_ply(const OrientedCloud& cloud);

} // namespace meshoffset
