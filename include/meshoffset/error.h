#pragma once
// The errors meshoffset throws for bad input, with the kind that also picks the CLI's exit code.

#include <stdexcept>
#include <string>

namespace meshoffset {

//! Process exit codes; documented in `meshoffset --help`.
enum class ExitCode : int {
    ok = 0,
    internal = 1,         // a bug: an invariant failed
    usage = 2,            // bad command line
    input_missing = 3,    // input file missing or unreadable
    input_corrupt = 4,    // empty, truncated, corrupt file or unknown format
    input_nonfinite = 5,  // NaN or Inf coordinates
    input_topology = 6,   // open, non-manifold, inconsistently oriented or degenerate mesh
    bad_distance = 7,     // distance zero, negative, non-finite or absurd
    output_path = 8,      // output not writable, or equal to the input
    defective_result = 9, // the result failed its closedness/manifold checks
    some_failed = 10,     // batch: some parts failed
};

class InputError : public std::runtime_error {
public:
    InputError(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
    ExitCode code() const { return code_; }

private:
    ExitCode code_;
};

} // namespace meshoffset
