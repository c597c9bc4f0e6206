// The surfel rule on a Vulkan device (shaders/surfel_gather.comp). The shader works in float, so
// the numbers are kept small and the float error is taken out of the tests' slack:
//  * positions and depths are relative to the middle of the view's discs (surfel_rule.h), so
//    |a|, |b| <= A and |depth| <= S;
//  * steep discs are flat bounds, so |ga|, |gb| <= 10 and a bound's terms are at most
//    M = S + 20 R (R the disc radius);
// A bound is three float operations on inputs rounded once, each off by at most half an ulp
// of M, and a point's depth by half an ulp of S: 8 FLT_EPSILON M covers both with room, and the
// shader compares with eps_depth less that margin. Extents are grown by 16 FLT_EPSILON (A + R)
// (extent_growth, for both backends) and the disc radius by a relative 1e-5, so rounding can
// only make a disc count in more places. Every point the shader accepts, the exact-arithmetic rule accepts too. When the
// margin would eat half of eps_depth (huge part, tiny tolerance) the backend refuses and the
// caller falls back.
#include "surfel_vulkan.h"

#include <cfloat>
#include <chrono>
#include <cstring>

#include "error.h"
#include "spirv/surfel_gather_comp.h"

namespace meshoffset::render {
namespace {

constexpr uint32_t kGroup = 64; // local_size_x of the shader
constexpr double kMarginOfEpsMax = 0.5;
constexpr uint32_t kBindings = 8;
static_assert(kAlsoOn == 4, "the shader reads one uvec4 per point");

struct Push {
    uint32_t count;
    int32_t W, H;
    float radius, amin, bmin, cell, eps;
};

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkMemoryPropertyFlags kHost = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;

double seconds_since(std::chrono::steady_clock::time_point t)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

} // namespace

struct VulkanSplatter::Impl {
    Context& ctx;
    size_t capacity, sheets;
    Buffer geo0, geo1, meta, start, items, clip, accept, skip;
    size_t start_capacity = 0;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;

    Impl(Context& c, size_t n, size_t sheet_count) : ctx(c), capacity(std::max<size_t>(n, 1)), sheets(std::max<size_t>(sheet_count, 1))
    {
        const VkDeviceSize limit = ctx.limits().maxStorageBufferRange;
        if (capacity * 16 > limit || sheets * kClipEdges * 16 > limit)
            throw RenderError("cloud of " + std::to_string(n) + " points exceeds the device's storage buffer range (" +
                              std::to_string(limit >> 20) + " MiB)");
        geo0 = Buffer(ctx, capacity * 16, kStorage, kHost);
        geo1 = Buffer(ctx, capacity * 16, kStorage, kHost);
        meta = Buffer(ctx, capacity * 8, kStorage, kHost);
        items = Buffer(ctx, capacity * 4, kStorage, kHost);
        accept = Buffer(ctx, capacity * 4, kStorage, kHost);
        skip = Buffer(ctx, capacity * 16, kStorage, kHost);
        clip = Buffer(ctx, sheets * kClipEdges * 16, kStorage, kHost);
        const VkDevice d = ctx.device();

        VkDescriptorSetLayoutBinding bindings[kBindings];
        for (uint32_t b = 0; b < kBindings; ++b)
            bindings[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
        VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
        sli.bindingCount = kBindings;
        sli.pBindings = bindings;
        VK_CHECK(vkCreateDescriptorSetLayout(d, &sli, nullptr, &set_layout));
        VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push)};
        VkPipelineLayoutCreateInfo lci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        lci.setLayoutCount = 1;
        lci.pSetLayouts = &set_layout;
        lci.pushConstantRangeCount = 1;
        lci.pPushConstantRanges = &range;
        VK_CHECK(vkCreatePipelineLayout(d, &lci, nullptr, &layout));

        VkShaderModule module = make_shader(d, surfel_gather_comp_spv, sizeof(surfel_gather_comp_spv));
        VkComputePipelineCreateInfo pci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
        pci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        pci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
        pci.stage.module = module;
        pci.stage.pName = "main";
        pci.layout = layout;
        const VkResult r = vkCreateComputePipelines(d, VK_NULL_HANDLE, 1, &pci, nullptr, &pipeline);
        vkDestroyShaderModule(d, module, nullptr);
        vk_check(r, "vkCreateComputePipelines");

        VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kBindings};
        VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        dpi.maxSets = 1;
        dpi.poolSizeCount = 1;
        dpi.pPoolSizes = &size;
        dpi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
        VK_CHECK(vkCreateDescriptorPool(d, &dpi, nullptr, &pool));
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = pool;
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &set_layout;
        VK_CHECK(vkAllocateDescriptorSets(d, &ai, &set));
    }

    //! The cell table's size changes per view: (re)bind everything when it grows.
    void bind(size_t cells)
    {
        if (cells > start_capacity) {
            if (cells * 4 > ctx.limits().maxStorageBufferRange) throw RenderError("view grid too large for a storage buffer");
            start = Buffer(ctx, cells * 4, kStorage, kHost);
            start_capacity = cells;
            const Buffer* buffers[kBindings] = {&geo0, &geo1, &meta, &start, &items, &clip, &accept, &skip};
            VkDescriptorBufferInfo infos[kBindings];
            VkWriteDescriptorSet writes[kBindings];
            for (uint32_t b = 0; b < kBindings; ++b) {
                infos[b] = {buffers[b]->buffer, 0, VK_WHOLE_SIZE};
                writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                writes[b].dstSet = set;
                writes[b].dstBinding = b;
                writes[b].descriptorCount = 1;
                writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
                writes[b].pBufferInfo = &infos[b];
            }
            vkUpdateDescriptorSets(ctx.device(), kBindings, writes, 0, nullptr);
        }
    }

    ~Impl()
    {
        const VkDevice d = ctx.device();
        vkDeviceWaitIdle(d);
        vkDestroyDescriptorPool(d, pool, nullptr);
        vkDestroyPipeline(d, pipeline, nullptr);
        vkDestroyPipelineLayout(d, layout, nullptr);
        vkDestroyDescriptorSetLayout(d, set_layout, nullptr);
    }
};

VulkanSplatter::VulkanSplatter(Context& ctx, size_t max_points, size_t sheets)
    : impl_(std::make_unique<Impl>(ctx, max_points, sheets))
{
}
VulkanSplatter::~VulkanSplatter() = default;

size_t VulkanSplatter::splat_view(const ViewDiscs& v, const SheetIds& ids,
                                  const std::vector<std::array<uint32_t, kAlsoOn>>& also, const std::vector<Extent>& extent,
                                  double eps,
                                  ValidMask& accept, size_t& tested, Times& times)
{
    Impl& im = *impl_;
    tested = 0;
    const size_t n = v.disc.size();
    if (n == 0) return 0;
    MO_ASSERT(n <= im.capacity && extent.size() <= im.sheets);
    const auto t_render = std::chrono::steady_clock::now();
    const double margin = 8 * double(FLT_EPSILON) * (v.extent_depth + 20 * v.radius);
    if (margin > kMarginOfEpsMax * eps)
        throw RenderError("float depth precision (" + std::to_string(margin) + ") too coarse for eps_depth " +
                          std::to_string(eps) + " at this size and tolerance");

    std::vector<float> geo0(4 * n), geo1(4 * n);
    std::vector<uint32_t> meta(2 * n), skip(4 * n);
    for (size_t k = 0; k < n; ++k) {
        const Disc& d = v.disc[k];
        const float g0[4] = {float(d.a), float(d.b), float(d.s0), float(d.ga)};
        const float g1[4] = {float(d.gb), float(d.top), float(d.depth), 0.f};
        std::memcpy(&geo0[4 * k], g0, sizeof g0);
        std::memcpy(&geo1[4 * k], g1, sizeof g1);
        meta[2 * k] = ids.id[v.facing[k]], meta[2 * k + 1] = d.tested;
        std::memcpy(&skip[4 * k], also[v.facing[k]].data(), 16);
        tested += d.tested;
    }
    std::vector<float> clip(extent.size() * kClipEdges * 4, 0.f);
    for (size_t sh = 0; sh < extent.size(); ++sh)
        for (int k = 0; k < kClipEdges; ++k) {
            float* e = &clip[(sh * kClipEdges + k) * 4];
            if (k < extent[sh].edges)
                e[0] = float(extent[sh].edge[k][0]), e[1] = float(extent[sh].edge[k][1]), e[2] = float(extent[sh].edge[k][2]);
            else
                e[2] = 1.f; // always inside
        }
    im.bind(v.start.size());
    im.geo0.upload(geo0.data(), geo0.size() * sizeof(float));
    im.geo1.upload(geo1.data(), geo1.size() * sizeof(float));
    im.meta.upload(meta.data(), meta.size() * sizeof(uint32_t));
    im.start.upload(v.start.data(), v.start.size() * sizeof(uint32_t));
    im.items.upload(v.items.data(), v.items.size() * sizeof(uint32_t));
    im.clip.upload(clip.data(), clip.size() * sizeof(float));
    im.skip.upload(skip.data(), skip.size() * sizeof(uint32_t));

    const Push push{uint32_t(n),         v.W,           v.H,           float(v.radius * (1 + 1e-5)), float(v.amin),
                    float(v.bmin),       float(v.cell), float(eps - margin)};
    im.ctx.submit([&](VkCommandBuffer cb) {
        vkCmdFillBuffer(cb, im.accept.buffer, 0, VK_WHOLE_SIZE, 0);
        VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &mb, 0, nullptr, 0,
                             nullptr);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, im.pipeline);
        vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, im.layout, 0, 1, &im.set, 0, nullptr);
        vkCmdPushConstants(cb, im.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push), &push);
        vkCmdDispatch(cb, uint32_t((n + kGroup - 1) / kGroup), 1, 1);
    });
    times.render_s = seconds_since(t_render);

    const auto t_read = std::chrono::steady_clock::now();
    std::vector<uint32_t> seen(n);
    im.accept.download(seen.data(), n * 4);
    size_t accepted = 0;
    for (size_t k = 0; k < n; ++k)
        if (seen[k] && !accept[v.facing[k]]) accept[v.facing[k]] = 1, ++accepted;
    times.readback_s = seconds_since(t_read);
    return accepted;
}

} // namespace meshoffset::render
