#pragma once

// Error policy (see STYLE.md §7):
//  - bad user input or a broken precondition -> throw InputError with a one-line message that
//    names the parameter and value, and an ExitCode that the CLI returns;
//  - internal invariants -> MO_ASSERT (active in every build: a broken invariant in geometry
//    code is a bug we want to hear about, not a silently wrong mesh);
//  - environment failures in render/ are returned as values, never thrown out of render/.
// Only tools/ catches, prints one line and chooses the exit code.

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

class InternalError : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

[[noreturn]] void assert_failed(const char* expr, const char* file, int line);

} // namespace meshoffset

#define MO_ASSERT(expr) ((expr) ? (void)0 : ::meshoffset::assert_failed(#expr, __FILE__, __LINE__))
