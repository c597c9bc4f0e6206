#pragma once
// Internal to render/: the Vulkan backend of the surfel prefilter. A compute pipeline applies
// the rule of surfel_rule.h with 32-bit atomics on storage buffers; errors throw RenderError.

#include <memory>
#include <vector>

#include "surfel_rule.h"
#include "vk_util.h"

namespace meshoffset::render {

class VulkanSplatter {
public:
    //! Buffers are sized for \p max_points discs and reused by every view.
    VulkanSplatter(Context& ctx, size_t max_points);
    ~VulkanSplatter();
    VulkanSplatter(const VulkanSplatter&) = delete;
    VulkanSplatter& operator=(const VulkanSplatter&) = delete;

    struct Times {
        double render_s = 0, readback_s = 0;
    };
    //! One view, like the CPU splatter's; \p sheet_id is a dense 32-bit id per cloud point.
    size_t splat_view(const OffsetCloud& cloud, const std::vector<uint32_t>& sheet_id, const View& view,
                      const ViewFrame& frame, double eps, ValidMask& accept, size_t& tested, Times& times);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace meshoffset::render
