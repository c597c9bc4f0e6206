#pragma once
// Internal to render/: a RAII headless context, buffers, images and one-shot submits. Errors
// throw RenderError, which each public render function catches and returns as a value.

#include <stdexcept>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "vk_context.h"

namespace meshoffset::render {

class RenderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

void vk_check(VkResult r, const char* what);
#define VK_CHECK(call) ::meshoffset::render::vk_check((call), #call)

//! Instance, chosen physical device, logical device with one graphics queue, command pool.
class Context {
public:
    Context();
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkDevice device() const { return device_; }
    VkPhysicalDevice physical() const { return physical_; }
    VkQueue queue() const { return queue_; }
    const DeviceInfo& info() const { return info_; }
    const VkPhysicalDeviceLimits& limits() const { return limits_; }
    uint32_t memory_type(uint32_t bits, VkMemoryPropertyFlags props) const;

    //! Record with \p record into a fresh command buffer, submit, wait.
    template <class F> void submit(F&& record)
    {
        VkCommandBuffer cb = begin_commands();
        record(cb);
        end_and_wait(cb);
    }

private:
    VkCommandBuffer begin_commands();
    void end_and_wait(VkCommandBuffer cb);

    VkInstance instance_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkPhysicalDeviceMemoryProperties memory_{};
    VkPhysicalDeviceLimits limits_{};
    DeviceInfo info_;
};

//! A buffer with its own memory.
struct Buffer {
    const Context* ctx = nullptr;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    Buffer() = default;
    Buffer(const Context& c, VkDeviceSize bytes, VkBufferUsageFlags usage, VkMemoryPropertyFlags props);
    Buffer(Buffer&& o) noexcept { *this = std::move(o); }
    Buffer& operator=(Buffer&& o) noexcept;
    ~Buffer();
    void upload(const void* data, size_t bytes); // host-visible only
    void download(void* data, size_t bytes) const;
};

//! A 2D image with its own memory and one view.
struct Image {
    const Context* ctx = nullptr;
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    Image() = default;
    Image(const Context& c, uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect);
    Image(Image&& o) noexcept { *this = std::move(o); }
    Image& operator=(Image&& o) noexcept;
    ~Image();
};

VkShaderModule make_shader(VkDevice device, const uint32_t* code, size_t bytes);

} // namespace meshoffset::render
