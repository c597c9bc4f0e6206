#pragma once
// Internal to render/: the Vulkan backend of the surfel prefilter. A compute pipeline applies
// the rule of surfel_rule.h in double, one invocation per listed point; errors throw
// RenderError. The device must have shaderFloat64.

#include <memory>
#include <vector>

#include "surfel_rule.h"
#include "vk_util.h"

namespace meshoffset::render {

class VulkanSplatter {
public:
    //! Uploads the sheets once; per-view buffers are reused. \p max_buffer_bytes: a buffer
    //! limit below the device's (0: the device's), so that tests can make views need bands.
    VulkanSplatter(Context& ctx, const SheetGeometries& geo, size_t max_buffer_bytes = 0);
    ~VulkanSplatter();
    VulkanSplatter(const VulkanSplatter&) = delete;
    VulkanSplatter& operator=(const VulkanSplatter&) = delete;

    struct Times {
        double render_s = 0, readback_s = 0;
    };
    //! One view, like the CPU backend's.
    size_t splat_view(const OffsetCloud& cloud, const View& view, const ViewGrid& grid, double d, double eps,
                      ValidMask& accept, Times& times);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    size_t limit_;
};

} // namespace meshoffset::render
