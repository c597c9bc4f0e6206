#include "cloud/spacing.h"

#include <cmath>
#include <sstream>

#include "error.h"

namespace meshoffset {

Spacing choose_spacing(const SpacingOptions& o)
{
    auto require = [](double v, const char* name, bool zero_ok) {
        if (!std::isfinite(v) || v < 0 || (!zero_ok && v == 0)) {
            std::ostringstream s;
            s << name << " must be a positive finite number, got " << v;
            throw InputError(ExitCode::bad_distance, s.str());
        }
    };
    require(o.distance, "distance", false);
    require(o.tolerance, "tolerance", false);
    require(o.resolution, "resolution", true);
    Spacing s;
    s.distance = o.distance;
    s.tolerance = o.tolerance;
    s.final = o.resolution > 0 ? o.resolution : kSpacingSafety * std::sqrt(2 * o.distance * o.tolerance);
    const double max_final = kMaxBallOfDistance * o.distance / kBallOfSpacing;
    if (s.final > max_final) {
        s.final = max_final;
        s.capped = true;
    }
    s.dense = s.final / kDenseFactor;
    s.ball = kBallOfSpacing * s.final;
    s.trim_slack = kTrimSlackOfTolerance * o.tolerance;
    return s;
}

} // namespace meshoffset
