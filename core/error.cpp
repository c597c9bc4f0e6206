#include "error.h"

#include <sstream>

namespace meshoffset {

void assert_failed(const char* expr, const char* file, int line)
{
    std::ostringstream s;
    s << "internal error: " << expr << " failed at " << file << ":" << line;
    throw InternalError(s.str());
}

} // namespace meshoffset
