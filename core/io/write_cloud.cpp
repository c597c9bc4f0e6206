#include "io/write_cloud.h"

#include <sstream>

namespace meshoffset {

std::string cloud_ply(const OrientedCloud& c)
{
    std::ostringstream s;
    s.precision(17);
    s << "ply\nformat ascii 1.0\nelement vertex " << c.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty double nx\nproperty double ny\n"
         "property double nz\nproperty uchar crease\nend_header\n";
    for (size_t i = 0; i < c.size(); ++i)
        s << c.position[i].x << ' ' << c.position[i].y << ' ' << c.position[i].z << ' ' << c.normal[i].x << ' '
          << c.normal[i].y << ' ' << c.normal[i].z << ' ' << int(c.is_crease[i]) << '\n';
    return s.str();
}

} // namespace meshoffset
