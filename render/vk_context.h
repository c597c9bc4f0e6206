#pragma once
// Headless Vulkan: no window, no surface. A discrete or integrated GPU is preferred; Mesa's
// lavapipe (a CPU device) is the fallback. Failures are returned, never aborted.

#include <memory>
#include <string>

namespace meshoffset::render {

struct DeviceInfo {
    std::string name;
    std::string type;        // "discrete", "integrated", "cpu", "virtual", "other"
    std::string api_version; // e.g. "1.3.230"
    bool is_gpu = false;
    bool float64 = false; // shaderFloat64: the prefilter's shader computes in double
};

struct ProbeOutcome {
    bool ok = false;
    DeviceInfo device;
    std::string error; // set when !ok
};

//! Create an instance, pick the device the prefilter and renders would use, report it.
ProbeOutcome probe_vulkan();

//! Whether this machine has a device node that a GPU's Vulkan driver opens (/dev/dri/renderD*
//! for Mesa's drivers, /dev/nvidia* for NVIDIA's, /dev/dxg under WSL). Where there is none, the
//! only Vulkan device is a CPU one (lavapipe), and --prefilter auto needs no probe: starting
//! lavapipe in the probe's child cost the sample part at 2 % 60-150 ms of its 0.33 s wall.
bool may_have_gpu();

//! probe_vulkan() in a child process, so that the driver it loads stays out of this one: the
//! offset's --prefilter auto only asks whether there is a real GPU, and in-process lavapipe's
//! LLVM stayed mapped, 54 MB of every run's peak (itemb.off at 2 %: 160 MB against 110 MB).
//! A driver that crashes there is a failed probe, not a failed run. Falls back to probe_vulkan()
//! where no child can be made.
ProbeOutcome probe_vulkan_apart();

//! probe_vulkan_apart() begun now and answered later: the child probes while the caller goes on
//! (the driver's start took some 30 ms of every offset's wall time, while nothing else ran).
//! An answer never asked for is not waited for: the child is killed with this object.
class ProbeApart {
public:
    ProbeApart();
    ~ProbeApart();
    ProbeApart(const ProbeApart&) = delete;
    ProbeApart& operator=(const ProbeApart&) = delete;
    //! Waits for the child's answer the first time; the same answer after.
    const ProbeOutcome& answer();

private:
    int pid_ = -1, fd_ = -1;
    bool answered_ = false;
    ProbeOutcome outcome_;
};

} // namespace meshoffset::render
