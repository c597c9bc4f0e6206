#pragma once
// Command-line values shared by the subcommands, and their checks.

#include <string>

namespace meshoffset::cli {

//! Exit-code table printed at the end of `--help`.
extern const char* const kExitCodes;

//! A distance as given on the command line: absolute, or a percentage of the bbox diagonal.
struct DistanceArg {
    double value = 0;
    bool relative = false; // "2%" -> value 0.02, relative
};

//! Parse "0.5", "2%", "1e-3". \throw InputError(bad_distance) when it is not a finite number.
DistanceArg parse_distance(const std::string& text, const char* name);

//! Resolve against the diagonal and check: > 0 (or != 0 with \p allow_negative), finite, and
//! |d| at most kMaxRelativeDistance (operations.h) times the diagonal unless \p force. \throw InputError(bad_distance).
double resolve_distance(const DistanceArg& arg, double diagonal, bool force, const char* name, bool allow_negative = false);

} // namespace meshoffset::cli
