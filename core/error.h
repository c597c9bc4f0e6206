#pragma once

// Error policy (see STYLE.md §7):
//  - bad user input or a broken precondition -> throw InputError (public: meshoffset/error.h)
//    with a one-line message that names the parameter and value, and an ExitCode that the CLI
//    returns;
//  - internal invariants -> MO_ASSERT (active in every build: a broken invariant in geometry
//    code is a bug we want to hear about, not a silently wrong mesh);
//  - environment failures in render/ are returned as values, never thrown out of render/.
// Only tools/ catches, prints one line and chooses the exit code.

#include <stdexcept>
#include <string>

#include "meshoffset/error.h"

namespace meshoffset {

class InternalError : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

[[noreturn]] void assert_failed(const char* expr, const char* file, int line);

} // namespace meshoffset

#define MO_ASSERT(expr) ((expr) ? (void)0 : ::meshoffset::assert_failed(#expr, __FILE__, __LINE__))
