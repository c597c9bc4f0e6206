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

} // namespace meshoffset::render
