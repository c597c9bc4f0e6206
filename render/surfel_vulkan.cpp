// The surfel rule on a Vulkan device (shaders/surfel_gather.comp). The shader computes in
// double with the CPU's expressions (sheet_in_front), so the argument at the top of
// surfel_prefilter.cpp holds for it as written: roots and extents in double carry rounding of
// ~1e-16 relative, far inside the margins (extents grown by 1e-9, eps_depth a tenth of the
// slack below it). Image positions are double too, so the candidate radius needs no margin,
// and each entry's cell comes from the CPU's binning (a device's division may round otherwise,
// and a point near a cell's edge would then look at the wrong 3 x 3 cells).
// The two backends may differ only where a compiler contracts a multiply-add differently.
#include "surfel_vulkan.h"

#include <chrono>
#include <cstring>

#include "error.h"
#include "spirv/surfel_gather_comp.h"

namespace meshoffset::render {
namespace {

constexpr uint32_t kGroup = 64; // local_size_x of the shader
constexpr uint32_t kBindings = 7;
constexpr uint32_t kTested = 0x80000000u;

struct Push {
    double dir[4];
    double d, eps, radius;
    uint32_t count;
    int32_t W, H;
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
    Buffer position, geo, nb, ab, meta, start, accept;
    size_t start_capacity = 0;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;

    Impl(Context& c, const OffsetCloud& cloud, const SheetGeometries& sheets) : ctx(c), capacity(std::max<size_t>(cloud.size(), 1))
    {
        const VkDeviceSize limit = ctx.limits().maxStorageBufferRange;
        const size_t sheet_bytes = std::max<size_t>(sheets.sheet.size(), 1) * 4 * 32, nb_bytes = std::max<size_t>(sheets.nb.size(), 1) * 32;
        if (capacity * 32 > limit || sheet_bytes > limit || nb_bytes > limit)
            throw RenderError("cloud of " + std::to_string(cloud.size()) + " points exceeds the device's storage buffer range (" +
                              std::to_string(limit >> 20) + " MiB)");
        position = Buffer(ctx, capacity * 32, kStorage, kHost);
        geo = Buffer(ctx, sheet_bytes, kStorage, kHost);
        nb = Buffer(ctx, nb_bytes, kStorage, kHost);
        ab = Buffer(ctx, capacity * 16, kStorage, kHost);
        meta = Buffer(ctx, capacity * 16, kStorage, kHost);
        accept = Buffer(ctx, capacity * 4, kStorage, kHost);

        std::vector<double> pos(4 * cloud.size());
        for (size_t i = 0; i < cloud.size(); ++i)
            for (int k = 0; k < 3; ++k) pos[4 * i + k] = cloud.position[i][k];
        position.upload(pos.data(), pos.size() * sizeof(double));
        std::vector<double> g(16 * sheets.sheet.size(), 0.0);
        for (size_t s = 0; s < sheets.sheet.size(); ++s) {
            const SheetGeometry& sh = sheets.sheet[s];
            const glm::dvec3 rows[4] = {sh.o, sh.e1, sh.e2, sh.n};
            const double w[4] = {double(int(sh.kind)), double(sh.nb_begin), double(sh.nb_end), sh.known ? 1.0 : 0.0};
            for (int r = 0; r < 4; ++r) {
                for (int k = 0; k < 3; ++k) g[16 * s + 4 * r + k] = rows[r][k];
                g[16 * s + 4 * r + 3] = w[r];
            }
        }
        geo.upload(g.data(), g.size() * sizeof(double));
        std::vector<double> n(4 * sheets.nb.size(), 0.0);
        for (size_t i = 0; i < sheets.nb.size(); ++i)
            for (int k = 0; k < 3; ++k) n[4 * i + k] = sheets.nb[i][k];
        nb.upload(n.data(), n.size() * sizeof(double));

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
            const Buffer* buffers[kBindings] = {&position, &geo, &nb, &ab, &meta, &start, &accept};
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

VulkanSplatter::VulkanSplatter(Context& ctx, const OffsetCloud& cloud, const SheetGeometries& geo)
    : impl_(std::make_unique<Impl>(ctx, cloud, geo))
{
}
VulkanSplatter::~VulkanSplatter() = default;

size_t VulkanSplatter::splat_view(const View& view, const ViewGrid& v, double d, double eps, ValidMask& accept,
                                  size_t& tested, Times& times)
{
    Impl& im = *impl_;
    tested = 0;
    const size_t n = v.size();
    if (n == 0) return 0;
    MO_ASSERT(n <= im.capacity);
    const auto t_render = std::chrono::steady_clock::now();
    std::vector<double> ab(2 * n);
    std::vector<uint32_t> meta(4 * n);
    for (int cy = 0; cy < v.H; ++cy)
        for (int cx = 0; cx < v.W; ++cx) {
            const size_t c = size_t(cy) * v.W + cx;
            for (uint32_t k = v.start[c]; k < v.start[c + 1]; ++k) {
                ab[2 * k] = v.a[k], ab[2 * k + 1] = v.b[k];
                // A point an earlier view accepted is not judged again.
                meta[4 * k] = v.sheet[k], meta[4 * k + 1] = v.point[k] | (v.tested[k] && !accept[v.point[k]] ? kTested : 0u);
                meta[4 * k + 2] = uint32_t(cx), meta[4 * k + 3] = uint32_t(cy);
                tested += v.tested[k];
            }
        }
    im.bind(v.start.size());
    im.ab.upload(ab.data(), ab.size() * sizeof(double));
    im.meta.upload(meta.data(), meta.size() * sizeof(uint32_t));
    im.start.upload(v.start.data(), v.start.size() * sizeof(uint32_t));

    const Push push{{view.dir.x, view.dir.y, view.dir.z, 0}, d, eps, v.radius, uint32_t(n), v.W, v.H};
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
        if (seen[k] && !accept[v.point[k]]) accept[v.point[k]] = 1, ++accepted;
    times.readback_s = seconds_since(t_read);
    return accepted;
}

} // namespace meshoffset::render
