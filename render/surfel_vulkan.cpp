// The surfel rule on a Vulkan device (shaders/surfel_splat.comp). The shader works in float, so
// the numbers are made small before upload and the float error is taken out of eps_depth:
//  * pixel positions travel as an integer pixel plus a fraction in [0, 1), so the distance from
//    a pixel centre to a disc centre is exact to ~1e-7 px wherever the disc is in the image;
//  * depths are relative to the middle of the view's depth range, so |depth| <= S;
//  * steep discs are flat bounds (surfel_rule.h), so |ga|, |gb| <= 10 h and every term of a
//    bound is at most M = S + (|ga| + |gb|)(reach + 1) + slope.
// A bound is four float operations on inputs rounded once, each off by at most half an ulp of
// M, and a point's depth by half an ulp of S: 8 FLT_EPSILON M covers both with room. The shader
// compares with eps_depth - that margin, so every point it accepts the exact-arithmetic rule
// accepts too. When the margin would eat most of eps_depth (huge part, tiny tolerance) the
// backend refuses and the caller falls back.
#include "surfel_vulkan.h"

#include <cfloat>
#include <chrono>
#include <cstring>

#include "error.h"
#include "spirv/surfel_splat_comp.h"

namespace meshoffset::render {
namespace {

constexpr uint32_t kTileEdge = 2048; // pixels; three uint maps of 16 MiB each
constexpr uint32_t kGroup = 64;      // local_size_x of the shader
constexpr double kMarginOfEpsMax = 0.5;
constexpr uint32_t kBindings = 9;

struct Push {
    uint32_t pass, count;
    int32_t ox, oy, tw, th;
    float reach, eps;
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
    size_t capacity;
    Buffer geo0, geo1, meta, list, clip, best1, sheet1, best2, accept;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;

    Impl(Context& c, size_t n, size_t sheets) : ctx(c), capacity(std::max<size_t>(n, 1))
    {
        const VkDeviceSize limit = ctx.limits().maxStorageBufferRange;
        const VkDeviceSize pixels = VkDeviceSize(kTileEdge) * kTileEdge;
        const VkDeviceSize clip_bytes = std::max<size_t>(sheets, 1) * kClipEdges * 16;
        if (capacity * 16 > limit || pixels * 4 > limit || clip_bytes > limit)
            throw RenderError("cloud of " + std::to_string(n) + " points exceeds the device's storage buffer range (" +
                              std::to_string(limit >> 20) + " MiB)");
        geo0 = Buffer(ctx, capacity * 16, kStorage, kHost);
        geo1 = Buffer(ctx, capacity * 16, kStorage, kHost);
        meta = Buffer(ctx, capacity * 16, kStorage, kHost);
        list = Buffer(ctx, capacity * 4, kStorage, kHost);
        accept = Buffer(ctx, capacity * 4, kStorage, kHost);
        clip = Buffer(ctx, clip_bytes, kStorage, kHost);
        best1 = Buffer(ctx, pixels * 4, kStorage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        sheet1 = Buffer(ctx, pixels * 4, kStorage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        best2 = Buffer(ctx, pixels * 4, kStorage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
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

        VkShaderModule module = make_shader(d, surfel_splat_comp_spv, sizeof(surfel_splat_comp_spv));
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
        VK_CHECK(vkCreateDescriptorPool(d, &dpi, nullptr, &pool));
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = pool;
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &set_layout;
        VK_CHECK(vkAllocateDescriptorSets(d, &ai, &set));
        const Buffer* buffers[kBindings] = {&geo0, &geo1, &meta, &list, &best1, &sheet1, &best2, &accept, &clip};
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
        vkUpdateDescriptorSets(d, kBindings, writes, 0, nullptr);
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

size_t VulkanSplatter::splat_view(const OffsetCloud& cloud, const SheetIds& ids, const std::vector<Extent>& extent,
                                  const View& view, const ViewFrame& f, double eps, ValidMask& accept, size_t& tested,
                                  Times& times)
{
    Impl& im = *impl_;
    tested = 0;
    const size_t n = f.facing.size();
    if (n == 0) return 0;
    MO_ASSERT(n <= im.capacity);
    const auto t_render = std::chrono::steady_clock::now();

    std::vector<Disc> discs(n);
    double lo = 1e300, hi = -1e300;
    for (size_t k = 0; k < n; ++k) {
        const Disc& d = discs[k] = disc_of(cloud, f.facing[k], view, f);
        lo = std::min({lo, d.s0, d.depth}), hi = std::max(hi, d.top);
        tested += d.tested;
    }
    const double mid = 0.5 * (lo + hi), S = 0.5 * (hi - lo);
    double M = S;
    for (const Disc& d : discs) M = std::max(M, S + (std::abs(d.ga) + std::abs(d.gb)) * (f.reach_px + 1) + d.slope);
    const double margin = 8 * double(FLT_EPSILON) * M;
    if (margin > kMarginOfEpsMax * eps)
        throw RenderError("float depth precision (" + std::to_string(margin) + ") too coarse for eps_depth " +
                          std::to_string(eps) + " at this size and tolerance");

    std::vector<float> geo0(4 * n), geo1(4 * n);
    std::vector<int32_t> meta(4 * n);
    const int tx = int((f.W + kTileEdge - 1) / kTileEdge), ty = int((f.H + kTileEdge - 1) / kTileEdge);
    std::vector<std::vector<uint32_t>> lists(size_t(tx) * ty);
    std::vector<char> has_point(lists.size(), 0);
    const double rp = f.reach_px + 1;
    for (size_t k = 0; k < n; ++k) {
        const Disc& d = discs[k];
        const double fa = std::floor(d.a), fb = std::floor(d.b);
        const float g0[4] = {float(d.a - fa), float(d.b - fb), float(d.s0 - mid), float(d.ga)};
        const float g1[4] = {float(d.gb), float(d.slope), float(d.top - mid), 0.f};
        std::memcpy(&geo0[4 * k], g0, sizeof g0);
        std::memcpy(&geo1[4 * k], g1, sizeof g1);
        meta[4 * k] = int32_t(fa), meta[4 * k + 1] = int32_t(fb);
        meta[4 * k + 2] = int32_t(ids.id[f.facing[k]]), meta[4 * k + 3] = d.tested;
        const int x0 = std::max(0, int((d.a - rp) / kTileEdge)), x1 = std::min(tx - 1, int((d.a + rp) / kTileEdge));
        const int y0 = std::max(0, int((d.b - rp) / kTileEdge)), y1 = std::min(ty - 1, int((d.b + rp) / kTileEdge));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) lists[size_t(y) * tx + x].push_back(uint32_t(k));
        if (d.tested) has_point[size_t(std::min(ty - 1, int(fb) / int(kTileEdge))) * tx + std::min(tx - 1, int(fa) / int(kTileEdge))] = 1;
    }
    std::vector<float> clip(extent.size() * kClipEdges * 4, 0.f);
    for (size_t sh = 0; sh < extent.size(); ++sh)
        for (int k = 0; k < kClipEdges; ++k) {
            float* e = &clip[(sh * kClipEdges + k) * 4];
            if (k < extent[sh].edges) e[0] = float(extent[sh].edge[k][0]), e[1] = float(extent[sh].edge[k][1]), e[2] = float(extent[sh].edge[k][2]);
            else e[2] = 1.f; // always inside
        }
    im.clip.upload(clip.data(), clip.size() * sizeof(float));
    im.geo0.upload(geo0.data(), geo0.size() * sizeof(float));
    im.geo1.upload(geo1.data(), geo1.size() * sizeof(float));
    im.meta.upload(meta.data(), meta.size() * sizeof(int32_t));

    const VkDeviceSize pixels = VkDeviceSize(kTileEdge) * kTileEdge * 4;
    auto barrier = [](VkCommandBuffer cb) {
        VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
        mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
        vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                             VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
    };
    bool first = true;
    for (size_t t = 0; t < lists.size(); ++t) {
        if (!has_point[t] || lists[t].empty()) continue;
        im.list.upload(lists[t].data(), lists[t].size() * 4);
        const int ox = int(t % tx) * int(kTileEdge), oy = int(t / tx) * int(kTileEdge);
        Push push{0, uint32_t(lists[t].size()), ox, oy, std::min(int(kTileEdge), f.W - ox), std::min(int(kTileEdge), f.H - oy),
                  float(f.reach_px), float(eps - margin)};
        im.ctx.submit([&](VkCommandBuffer cb) {
            if (first) vkCmdFillBuffer(cb, im.accept.buffer, 0, VK_WHOLE_SIZE, 0);
            vkCmdFillBuffer(cb, im.best1.buffer, 0, pixels, 0);
            vkCmdFillBuffer(cb, im.sheet1.buffer, 0, pixels, ~0u);
            vkCmdFillBuffer(cb, im.best2.buffer, 0, pixels, 0);
            vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, im.pipeline);
            vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, im.layout, 0, 1, &im.set, 0, nullptr);
            for (uint32_t pass = 0; pass < 4; ++pass) {
                barrier(cb);
                push.pass = pass;
                vkCmdPushConstants(cb, im.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push), &push);
                vkCmdDispatch(cb, (push.count + kGroup - 1) / kGroup, 1, 1);
            }
        });
        first = false;
    }
    times.render_s = seconds_since(t_render);
    if (first) return 0;

    const auto t_read = std::chrono::steady_clock::now();
    std::vector<uint32_t> seen(n);
    im.accept.download(seen.data(), n * 4);
    size_t accepted = 0;
    for (size_t k = 0; k < n; ++k)
        if (seen[k] && !accept[f.facing[k]]) accept[f.facing[k]] = 1, ++accepted;
    times.readback_s = seconds_since(t_read);
    return accepted;
}

} // namespace meshoffset::render
