// The surfel rule on a Vulkan device (shaders/surfel_gather.comp). The shader computes in
// double with the CPU's expressions (sheet_in_front), so the argument at the top of
// surfel_prefilter.cpp holds for it as written: roots and extents in double carry rounding of
// ~1e-16 relative, far inside the margins (extents grown by 1e-9, eps_depth a tenth of the
// slack below it). Image positions are double too, so the candidate radius needs no margin,
// and each entry's cell comes from the CPU's binning (a device's division may round otherwise,
// and a point near a cell's edge would then look at the wrong 3 x 3 cells).
// A view whose buffers would exceed the device's storage buffer range is done in bands of
// cell rows: entries are in cell order, so a band's queries and the rows around them are
// contiguous ranges.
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
    uint32_t first, count; // the band's queries: entries first .. first + count
    int32_t W, H;          // cells of the band's rows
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
    Buffer geo, nb;                          // the sheets, once
    Buffer position, ab, meta, start, accept; // one band of one view, grown on demand
    bool bound = false;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;

    Impl(Context& c, const SheetGeometries& sheets) : ctx(c)
    {
        const VkDeviceSize limit = ctx.limits().maxStorageBufferRange;
        const size_t sheet_bytes = std::max<size_t>(sheets.sheet.size(), 1) * 4 * 32, nb_bytes = std::max<size_t>(sheets.nb.size(), 1) * 32;
        if (sheet_bytes > limit || nb_bytes > limit)
            throw RenderError(std::to_string(sheets.sheet.size()) + " sheets exceed the device's storage buffer range (" +
                              std::to_string(limit >> 20) + " MiB)");
        geo = Buffer(ctx, sheet_bytes, kStorage, kHost);
        nb = Buffer(ctx, nb_bytes, kStorage, kHost);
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

    //! Grow the band buffers to hold these sizes; (re)bind everything when one is replaced.
    void reserve(size_t queries, size_t entries, size_t cells)
    {
        bool grown = !bound;
        auto grow = [&](Buffer& b, size_t bytes) {
            if (b.size >= bytes) return;
            b = Buffer(ctx, std::max<size_t>(bytes, 16), kStorage, kHost);
            grown = true;
        };
        grow(position, queries * 32), grow(accept, queries * 4), grow(ab, entries * 16), grow(meta, entries * 16);
        grow(start, cells * 4);
        if (!grown) return;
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
        bound = true;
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

VulkanSplatter::VulkanSplatter(Context& ctx, const SheetGeometries& geo, size_t max_buffer_bytes)
    : impl_(std::make_unique<Impl>(ctx, geo)), limit_(ctx.limits().maxStorageBufferRange)
{
    if (max_buffer_bytes) limit_ = std::min(limit_, max_buffer_bytes);
}
VulkanSplatter::~VulkanSplatter() = default;

size_t VulkanSplatter::splat_view(const OffsetCloud& cloud, const View& view, const ViewGrid& v, double d, double eps,
                                  ValidMask& accept, Times& times)
{
    Impl& im = *impl_;
    if (v.size() == 0) return 0;
    const auto t_render = std::chrono::steady_clock::now();
    double readback_s = 0;
    const size_t limit = limit_, W = size_t(v.W);
    auto row = [&](int y) { return v.start[size_t(y) * W]; }; // first entry of row y (y = H: the end)
    // Rows [y0, y1) are queried; rows [lo, hi) = one more on each side are read.
    struct Band {
        int lo, hi;
        size_t queries, entries, cells;
    };
    auto band = [&](int y0, int y1) {
        const int lo = std::max(0, y0 - 1), hi = std::min(v.H, y1 + 1);
        return Band{lo, hi, row(y1) - row(y0), row(hi) - row(lo), size_t(hi - lo) * W + 1};
    };
    auto fits = [&](int y0, int y1) {
        const Band b = band(y0, y1);
        return b.queries * 32 <= limit && b.entries * 16 <= limit && b.cells * 4 <= limit;
    };
    size_t accepted = 0;
    std::vector<double> ab, pos;
    std::vector<uint32_t> meta, start;
    for (int y0 = 0; y0 < v.H;) {
        int y1 = y0 + 1;
        if (!fits(y0, y1)) throw RenderError("one row of the view's cell grid exceeds the device's storage buffer range");
        while (y1 < v.H && fits(y0, y1 + 1)) ++y1;
        const Band b = band(y0, y1);
        const int lo = b.lo, hi = b.hi;
        const size_t nq = b.queries, ne = b.entries, nc = b.cells;
        const uint32_t e0 = row(lo), q0 = row(y0);
        ab.assign(2 * ne, 0), meta.assign(4 * ne, 0), pos.assign(4 * nq, 0), start.resize(nc);
        for (size_t c = 0; c < nc; ++c) start[c] = v.start[size_t(lo) * W + c] - e0;
        for (int cy = lo; cy < hi; ++cy)
            for (int cx = 0; cx < v.W; ++cx)
                for (uint32_t k = v.start[size_t(cy) * W + cx]; k < v.start[size_t(cy) * W + cx + 1]; ++k) {
                    const size_t e = k - e0;
                    ab[2 * e] = v.a[k], ab[2 * e + 1] = v.b[k];
                    // A point an earlier view accepted is not judged again.
                    const bool judge = v.tested[k] && !accept[v.point[k]] && cy >= y0 && cy < y1;
                    meta[4 * e] = v.sheet[k], meta[4 * e + 1] = judge ? kTested : 0u;
                    meta[4 * e + 2] = uint32_t(cx), meta[4 * e + 3] = uint32_t(cy - lo);
                    if (judge)
                        for (int i = 0; i < 3; ++i) pos[4 * (k - q0) + i] = cloud.position[v.point[k]][i];
                }
        im.reserve(nq, ne, nc);
        im.ab.upload(ab.data(), ab.size() * sizeof(double));
        im.meta.upload(meta.data(), meta.size() * sizeof(uint32_t));
        im.start.upload(start.data(), start.size() * sizeof(uint32_t));
        im.position.upload(pos.data(), pos.size() * sizeof(double));
        const Push push{{view.dir.x, view.dir.y, view.dir.z, 0}, d, eps, v.radius, q0 - e0, uint32_t(nq), v.W, hi - lo};
        im.ctx.submit([&](VkCommandBuffer cb) {
            vkCmdFillBuffer(cb, im.accept.buffer, 0, VK_WHOLE_SIZE, 0);
            VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
            mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
            mb.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
            vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &mb, 0,
                                 nullptr, 0, nullptr);
            vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, im.pipeline);
            vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, im.layout, 0, 1, &im.set, 0, nullptr);
            vkCmdPushConstants(cb, im.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push), &push);
            vkCmdDispatch(cb, uint32_t((nq + kGroup - 1) / kGroup), 1, 1);
        });
        const auto t_read = std::chrono::steady_clock::now();
        std::vector<uint32_t> seen(nq);
        im.accept.download(seen.data(), nq * 4);
        for (size_t q = 0; q < nq; ++q) {
            const uint32_t i = v.point[q0 + q];
            if (seen[q] && !accept[i]) accept[i] = 1, ++accepted;
        }
        readback_s += seconds_since(t_read);
        y0 = y1;
    }
    times.readback_s = readback_s;
    times.render_s = seconds_since(t_render) - readback_s;
    return accepted;
}

} // namespace meshoffset::render
