// Offscreen attachments -> copy to a host-visible buffer -> map (the "Sascha" readback
// sequence), with RAII wrappers and errors as values.
#include "mesh_image.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "vk_util.h"

#include "spirv/mesh_frag.h"
#include "spirv/mesh_vert.h"

namespace meshoffset::render {
namespace {

struct Vertex {
    float pos[3], normal[3], color[4];
};
struct Push {
    glm::mat4 view_proj;
    glm::vec4 light;
};

constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
// Fraction of the image the part's bounding sphere may fill.
constexpr double kFill = 0.92;

void append(std::vector<Vertex>& out, const Mesh& m, const glm::vec4& color, const std::vector<glm::vec3>* fc)
{
    for (size_t f = 0; f < m.triangles.size(); ++f) {
        const auto& t = m.triangles[f];
        const glm::dvec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
        glm::dvec3 n = glm::cross(b - a, c - a);
        const double len = glm::length(n);
        n = len > 0 ? n / len : glm::dvec3(0, 0, 1);
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 p = m.positions[t[k]];
            const glm::vec4 col = fc ? glm::vec4((*fc)[f], color.a) : color;
            out.push_back({{float(p.x), float(p.y), float(p.z)},
                           {float(n.x), float(n.y), float(n.z)},
                           {col.r, col.g, col.b, col.a}});
        }
    }
}

glm::dvec3 view_direction(const std::string& v)
{
    // Direction from the part towards the camera.
    if (v == "x") return {1, 0, 0};
    if (v == "-x") return {-1, 0, 0};
    if (v == "y") return {0, 1, 0};
    if (v == "-y") return {0, -1, 0};
    if (v == "z") return {0, 0, 1};
    if (v == "-z") return {0, 0, -1};
    if (v == "iso") return glm::normalize(glm::dvec3(1, -1.3, 0.9));
    throw RenderError("unknown view '" + v + "' (iso, x, y, z, -x, -y, -z)");
}

class MeshRenderer {
public:
    MeshRenderer(Context& ctx, uint32_t w, uint32_t h) : ctx_(ctx), w_(w), h_(h)
    {
        color_ = Image(ctx, w, h, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                       VK_IMAGE_ASPECT_COLOR_BIT);
        depth_ = Image(ctx, w, h, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
        make_pass();
        make_pipelines();
    }
    ~MeshRenderer()
    {
        VkDevice d = ctx_.device();
        vkDestroyPipeline(d, opaque_, nullptr);
        vkDestroyPipeline(d, blended_, nullptr);
        vkDestroyPipelineLayout(d, layout_, nullptr);
        vkDestroyFramebuffer(d, framebuffer_, nullptr);
        vkDestroyRenderPass(d, pass_, nullptr);
    }

    std::vector<uint8_t> draw(const std::vector<Vertex>& opaque, const std::vector<Vertex>& blended, const Push& push,
                              const glm::vec3& bg)
    {
        const size_t n_all = opaque.size() + blended.size();
        Buffer vb(ctx_, std::max<size_t>(1, n_all) * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                  VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        std::vector<Vertex> all(opaque);
        all.insert(all.end(), blended.begin(), blended.end());
        if (!all.empty()) vb.upload(all.data(), all.size() * sizeof(Vertex));
        Buffer readback(ctx_, VkDeviceSize(w_) * h_ * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        ctx_.submit([&](VkCommandBuffer cb) {
            VkClearValue clear[2];
            clear[0].color = {{bg.r, bg.g, bg.b, 1.0f}};
            clear[1].depthStencil = {1.0f, 0};
            VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
            rbi.renderPass = pass_;
            rbi.framebuffer = framebuffer_;
            rbi.renderArea = {{0, 0}, {w_, h_}};
            rbi.clearValueCount = 2;
            rbi.pClearValues = clear;
            vkCmdBeginRenderPass(cb, &rbi, VK_SUBPASS_CONTENTS_INLINE);
            VkViewport vp{0, 0, float(w_), float(h_), 0, 1};
            VkRect2D sc{{0, 0}, {w_, h_}};
            vkCmdSetViewport(cb, 0, 1, &vp);
            vkCmdSetScissor(cb, 0, 1, &sc);
            VkDeviceSize off = 0;
            vkCmdBindVertexBuffers(cb, 0, 1, &vb.buffer, &off);
            vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push), &push);
            if (!opaque.empty()) {
                vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, opaque_);
                vkCmdDraw(cb, uint32_t(opaque.size()), 1, 0, 0);
            }
            if (!blended.empty()) {
                vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, blended_);
                vkCmdDraw(cb, uint32_t(blended.size()), 1, uint32_t(opaque.size()), 0);
            }
            vkCmdEndRenderPass(cb);
            VkBufferImageCopy copy{};
            copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            copy.imageExtent = {w_, h_, 1};
            vkCmdCopyImageToBuffer(cb, color_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer, 1, &copy);
        });
        std::vector<uint8_t> rgba(size_t(w_) * h_ * 4);
        readback.download(rgba.data(), rgba.size());
        return rgba;
    }

private:
    void make_pass()
    {
        VkAttachmentDescription att[2]{};
        att[0].format = kColorFormat;
        att[0].samples = VK_SAMPLE_COUNT_1_BIT;
        att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        att[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        att[1] = att[0];
        att[1].format = kDepthFormat;
        att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
        VkAttachmentReference cref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
        VkAttachmentReference dref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
        VkSubpassDescription sub{};
        sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
        sub.colorAttachmentCount = 1;
        sub.pColorAttachments = &cref;
        sub.pDepthStencilAttachment = &dref;
        // The copy after the pass must see the colour writes.
        VkSubpassDependency dep{};
        dep.srcSubpass = 0;
        dep.dstSubpass = VK_SUBPASS_EXTERNAL;
        dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        dep.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
        dep.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
        dep.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
        VkRenderPassCreateInfo rci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
        rci.attachmentCount = 2;
        rci.pAttachments = att;
        rci.subpassCount = 1;
        rci.pSubpasses = &sub;
        rci.dependencyCount = 1;
        rci.pDependencies = &dep;
        VK_CHECK(vkCreateRenderPass(ctx_.device(), &rci, nullptr, &pass_));
        VkImageView views[2] = {color_.view, depth_.view};
        VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fci.renderPass = pass_;
        fci.attachmentCount = 2;
        fci.pAttachments = views;
        fci.width = w_;
        fci.height = h_;
        fci.layers = 1;
        VK_CHECK(vkCreateFramebuffer(ctx_.device(), &fci, nullptr, &framebuffer_));
    }

    void make_pipelines()
    {
        VkDevice d = ctx_.device();
        VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push)};
        VkPipelineLayoutCreateInfo lci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        lci.pushConstantRangeCount = 1;
        lci.pPushConstantRanges = &range;
        VK_CHECK(vkCreatePipelineLayout(d, &lci, nullptr, &layout_));
        VkShaderModule vs = make_shader(d, mesh_vert_spv, sizeof(mesh_vert_spv));
        VkShaderModule fs = make_shader(d, mesh_frag_spv, sizeof(mesh_frag_spv));
        VkPipelineShaderStageCreateInfo stages[2]{};
        stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vs, "main", nullptr};
        stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, fs, "main", nullptr};
        VkVertexInputBindingDescription bind{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
        VkVertexInputAttributeDescription attrs[3] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, pos)},
                                                      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
                                                      {2, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, color)}};
        VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
        vin.vertexBindingDescriptionCount = 1;
        vin.pVertexBindingDescriptions = &bind;
        vin.vertexAttributeDescriptionCount = 3;
        vin.pVertexAttributeDescriptions = attrs;
        VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
        ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
        VkPipelineViewportStateCreateInfo vps{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
        vps.viewportCount = 1;
        vps.scissorCount = 1;
        VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
        rs.polygonMode = VK_POLYGON_MODE_FILL;
        rs.cullMode = VK_CULL_MODE_NONE;
        rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
        rs.lineWidth = 1;
        VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
        ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
        VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
        ds.depthTestEnable = VK_TRUE;
        ds.depthWriteEnable = VK_TRUE;
        ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
        VkPipelineColorBlendAttachmentState blend{};
        blend.colorWriteMask = 0xf;
        VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
        cb.attachmentCount = 1;
        cb.pAttachments = &blend;
        VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
        VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
        dy.dynamicStateCount = 2;
        dy.pDynamicStates = dyn;
        VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
        gci.stageCount = 2;
        gci.pStages = stages;
        gci.pVertexInputState = &vin;
        gci.pInputAssemblyState = &ia;
        gci.pViewportState = &vps;
        gci.pRasterizationState = &rs;
        gci.pMultisampleState = &ms;
        gci.pDepthStencilState = &ds;
        gci.pColorBlendState = &cb;
        gci.pDynamicState = &dy;
        gci.layout = layout_;
        gci.renderPass = pass_;
        VkResult r = vkCreateGraphicsPipelines(d, VK_NULL_HANDLE, 1, &gci, nullptr, &opaque_);
        if (r == VK_SUCCESS) {
            // Translucent: blended over what is drawn, without hiding what lies behind it.
            ds.depthWriteEnable = VK_FALSE;
            blend.blendEnable = VK_TRUE;
            blend.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
            blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
            blend.colorBlendOp = VK_BLEND_OP_ADD;
            blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
            blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
            blend.alphaBlendOp = VK_BLEND_OP_ADD;
            r = vkCreateGraphicsPipelines(d, VK_NULL_HANDLE, 1, &gci, nullptr, &blended_);
        }
        vkDestroyShaderModule(d, vs, nullptr);
        vkDestroyShaderModule(d, fs, nullptr);
        vk_check(r, "vkCreateGraphicsPipelines");
    }

    Context& ctx_;
    uint32_t w_, h_;
    Image color_, depth_;
    VkRenderPass pass_ = VK_NULL_HANDLE;
    VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline opaque_ = VK_NULL_HANDLE, blended_ = VK_NULL_HANDLE;
};

} // namespace

ImageOutcome render_mesh_image(const Mesh& mesh, const ImageOptions& o)
{
    ImageOutcome out;
    try {
        if (o.width == 0 || o.height == 0 || o.width > 16384 || o.height > 16384)
            throw RenderError("image size must be between 1 and 16384 pixels");
        Context ctx;
        out.device = ctx.info().name;
        Box box = bounding_box(mesh);
        if (o.overlay)
            for (const auto& p : o.overlay->positions) box.extend(p);
        if (box.lo.x > box.hi.x) throw RenderError("nothing to render: the mesh is empty");
        const glm::dvec3 centre = box.center();
        const double radius = std::max(0.5 * box.diagonal(), 1e-12);
        const glm::dvec3 dir = view_direction(o.view);
        const glm::dvec3 up = std::abs(dir.z) > 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
        const double aspect = double(o.width) / o.height;
        const double half_h = radius / kFill, half_w = half_h * aspect;
        out.pixels_per_unit = o.height / (2 * half_h);
        const glm::dmat4 view = glm::lookAt(centre + dir * (2 * radius), centre, up);
        // Vulkan clip space: y points down, depth in [0, 1].
        glm::dmat4 proj = glm::orthoRH_ZO(-half_w, half_w, -half_h, half_h, 0.0, 4 * radius);
        proj[1][1] *= -1;
        Push push;
        push.view_proj = glm::mat4(proj * view);
        const glm::dvec3 light = glm::normalize(dir + 0.6 * up + 0.3 * glm::cross(dir, up));
        push.light = glm::vec4(float(light.x), float(light.y), float(light.z), 0);

        std::vector<Vertex> opaque, blended;
        if (o.overlay) {
            append(opaque, *o.overlay, o.overlay_color, nullptr);
            glm::vec4 c = o.color;
            c.a = o.translucency;
            append(blended, mesh, c, o.face_colors);
        } else {
            append(opaque, mesh, o.color, o.face_colors);
        }
        MeshRenderer renderer(ctx, o.width, o.height);
        out.rgba = renderer.draw(opaque, blended, push, o.background);
        out.width = o.width, out.height = o.height;
        out.ok = true;
    } catch (const std::exception& e) {
        out.ok = false;
        out.error = e.what();
    }
    return out;
}

} // namespace meshoffset::render
