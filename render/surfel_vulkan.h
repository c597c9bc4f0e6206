#pragma once
// Internal to render/: the Vulkan backend of the surfel prefilter. A compute pipeline applies
// the rule of surfel_rule.h, one invocation per disc; errors throw RenderError.

#include <memory>
#include <vector>

#include "surfel_rule.h"
#include "vk_util.h"

namespace meshoffset::render {

class VulkanSplatter {
public:
    //! Buffers are sized for \p max_points discs and \p sheets extents, reused by every view.
    VulkanSplatter(Context& ctx, size_t max_points, size_t sheets);
    ~VulkanSplatter();
    VulkanSplatter(const VulkanSplatter&) = delete;
    VulkanSplatter& operator=(const VulkanSplatter&) = delete;

    struct Times {
        double render_s = 0, readback_s = 0;
    };
    //! One view, like the CPU backend's.
    size_t splat_view(const ViewDiscs& discs, const SheetIds& ids, const std::vector<std::array<uint32_t, kAlsoOn>>& also,
                      const std::vector<Extent>& extent, double eps,
                      ValidMask& accept, size_t& tested, Times& times);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace meshoffset::render
