#pragma once
// Progress and cancellation, passed in (OpenVDB's NullInterrupter pattern); null means silent.

#include <string>

namespace meshoffset {

class Progress {
public:
    virtual ~Progress() = default;
    //! A stage begins; called from the pipeline's thread only.
    virtual void stage(const std::string& name) = 0;
    //! A stage ended, with a one-line summary of what it produced.
    virtual void done(const std::string& summary) = 0;
};

} // namespace meshoffset
