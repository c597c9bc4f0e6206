#include "cli_options.h"

#include <cmath>
#include <sstream>

#include "error.h"
#include "operations.h"

namespace meshoffset::cli {

const char* const kExitCodes = R"(Exit codes:
  0  success
  1  internal error (a bug; please report it)
  2  bad command line
  3  input file missing or unreadable
  4  input empty, truncated, corrupt, or of an unknown format
  5  input has NaN or Inf coordinates
  6  input is open, non-manifold, inconsistently oriented or has degenerate faces
  7  distance (or tolerance) is zero, negative, non-finite, or absurd (> 10x the diagonal; --force)
  8  output path not writable, of an unknown format, or the same as the input
  9  result failed its checks: not watertight, or off the offset by more than the tolerance, or
     self-intersecting, after repair (written only with --keep-defective)
 10  batch: some parts failed)";

DistanceArg parse_distance(const std::string& text, const char* name)
{
    DistanceArg arg;
    std::string s = text;
    if (!s.empty() && s.back() == '%') {
        arg.relative = true;
        s.pop_back();
    }
    std::istringstream in(s);
    double v = 0;
    in >> v;
    if (s.empty() || in.fail() || !in.eof())
        throw InputError(ExitCode::bad_distance, std::string(name) + " '" + text + "' is not a number");
    if (!std::isfinite(v)) throw InputError(ExitCode::bad_distance, std::string(name) + " '" + text + "' is not finite");
    arg.value = arg.relative ? v / 100.0 : v;
    return arg;
}

double resolve_distance(const DistanceArg& arg, double diagonal, bool force, const char* name, bool allow_negative)
{
    return resolve_length(arg.value, arg.relative, diagonal, force, name, allow_negative);
}

} // namespace meshoffset::cli
