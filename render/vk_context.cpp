#include "vk_context.h"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "vk_util.h"

namespace meshoffset::render {
namespace {

int device_rank(VkPhysicalDeviceType t)
{
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
    }
}

const char* type_name(VkPhysicalDeviceType t)
{
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
    }
}

} // namespace

void vk_check(VkResult r, const char* what)
{
    if (r != VK_SUCCESS) throw RenderError(std::string(what) + " failed (VkResult " + std::to_string(int(r)) + ")");
}

Context::Context()
{
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "meshoffset";
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    if (vkCreateInstance(&ici, nullptr, &instance_) != VK_SUCCESS)
        throw RenderError("vkCreateInstance failed; is a Vulkan driver (mesa-vulkan-drivers) installed?");
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance_, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance_, &n, devices.data());
    int best_rank = 99;
    VkPhysicalDeviceProperties best{};
    for (VkPhysicalDevice d : devices) {
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(d, &props);
        uint32_t nq = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(d, &nq, nullptr);
        std::vector<VkQueueFamilyProperties> qs(nq);
        vkGetPhysicalDeviceQueueFamilyProperties(d, &nq, qs.data());
        for (uint32_t q = 0; q < nq; ++q)
            if ((qs[q].queueFlags & VK_QUEUE_GRAPHICS_BIT) && (qs[q].queueFlags & VK_QUEUE_COMPUTE_BIT) &&
                device_rank(props.deviceType) < best_rank) {
                best_rank = device_rank(props.deviceType), physical_ = d, best = props, queue_family_ = q;
                break;
            }
    }
    if (!physical_) {
        vkDestroyInstance(instance_, nullptr);
        throw RenderError("no Vulkan device with a graphics and compute queue");
    }
    info_.name = best.deviceName;
    info_.type = type_name(best.deviceType);
    info_.is_gpu = best_rank <= 1;
    info_.api_version = std::to_string(VK_API_VERSION_MAJOR(best.apiVersion)) + "." +
                        std::to_string(VK_API_VERSION_MINOR(best.apiVersion)) + "." +
                        std::to_string(VK_API_VERSION_PATCH(best.apiVersion));
    limits_ = best.limits;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = queue_family_;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkPhysicalDeviceFeatures supported{};
    vkGetPhysicalDeviceFeatures(physical_, &supported);
    info_.float64 = supported.shaderFloat64 == VK_TRUE;
    VkPhysicalDeviceFeatures wanted{}; // core Vulkan 1.1, and doubles in shaders where there are any
    wanted.shaderFloat64 = supported.shaderFloat64;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.pEnabledFeatures = &wanted;
    if (vkCreateDevice(physical_, &dci, nullptr, &device_) != VK_SUCCESS) {
        vkDestroyInstance(instance_, nullptr);
        throw RenderError("vkCreateDevice failed on " + info_.name);
    }
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.queueFamilyIndex = queue_family_;
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    vkCreateCommandPool(device_, &pci, nullptr, &pool_);
}

Context::~Context()
{
    if (device_) {
        vkDeviceWaitIdle(device_);
        vkDestroyCommandPool(device_, pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

uint32_t Context::memory_type(uint32_t bits, VkMemoryPropertyFlags props) const
{
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & props) == props) return i;
    throw RenderError("no suitable Vulkan memory type");
}

VkCommandBuffer Context::begin_commands()
{
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cb;
    VK_CHECK(vkAllocateCommandBuffers(device_, &ai, &cb));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cb, &bi));
    return cb;
}

void Context::end_and_wait(VkCommandBuffer cb)
{
    VK_CHECK(vkEndCommandBuffer(cb));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cb;
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence;
    VK_CHECK(vkCreateFence(device_, &fci, nullptr, &fence));
    const VkResult r = vkQueueSubmit(queue_, 1, &si, fence);
    if (r == VK_SUCCESS) vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX);
    vkDestroyFence(device_, fence, nullptr);
    vkFreeCommandBuffers(device_, pool_, 1, &cb);
    vk_check(r, "vkQueueSubmit");
}

namespace {

VkDeviceMemory allocate(const Context& c, const VkMemoryRequirements& req, VkMemoryPropertyFlags props)
{
    VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = c.memory_type(req.memoryTypeBits, props);
    VkDeviceMemory memory;
    VK_CHECK(vkAllocateMemory(c.device(), &mai, nullptr, &memory));
    return memory;
}

} // namespace

Buffer::Buffer(const Context& c, VkDeviceSize bytes, VkBufferUsageFlags usage, VkMemoryPropertyFlags props)
    : ctx(&c), size(bytes)
{
    VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bci.size = bytes;
    bci.usage = usage;
    VK_CHECK(vkCreateBuffer(c.device(), &bci, nullptr, &buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(c.device(), buffer, &req);
    memory = allocate(c, req, props);
    VK_CHECK(vkBindBufferMemory(c.device(), buffer, memory, 0));
}

Buffer& Buffer::operator=(Buffer&& o) noexcept
{
    std::swap(ctx, o.ctx), std::swap(buffer, o.buffer), std::swap(memory, o.memory), std::swap(size, o.size);
    return *this;
}

Buffer::~Buffer()
{
    if (!ctx) return;
    vkDestroyBuffer(ctx->device(), buffer, nullptr);
    vkFreeMemory(ctx->device(), memory, nullptr);
}

void Buffer::upload(const void* data, size_t bytes)
{
    if (bytes == 0) return; // vkMapMemory takes no empty range, memcpy no null (UBSan: an empty scan)
    void* p = nullptr;
    VK_CHECK(vkMapMemory(ctx->device(), memory, 0, bytes, 0, &p));
    std::memcpy(p, data, bytes);
    vkUnmapMemory(ctx->device(), memory);
}

void Buffer::download(void* data, size_t bytes) const
{
    if (bytes == 0) return;
    void* p = nullptr;
    VK_CHECK(vkMapMemory(ctx->device(), memory, 0, bytes, 0, &p));
    std::memcpy(data, p, bytes);
    vkUnmapMemory(ctx->device(), memory);
}

Image::Image(const Context& c, uint32_t w, uint32_t h, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect)
    : ctx(&c)
{
    VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ici.imageType = VK_IMAGE_TYPE_2D;
    ici.format = format;
    ici.extent = {w, h, 1};
    ici.mipLevels = 1;
    ici.arrayLayers = 1;
    ici.samples = VK_SAMPLE_COUNT_1_BIT;
    ici.tiling = VK_IMAGE_TILING_OPTIMAL;
    ici.usage = usage;
    VK_CHECK(vkCreateImage(c.device(), &ici, nullptr, &image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(c.device(), image, &req);
    memory = allocate(c, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    VK_CHECK(vkBindImageMemory(c.device(), image, memory, 0));
    VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vci.image = image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = format;
    vci.subresourceRange = {aspect, 0, 1, 0, 1};
    VK_CHECK(vkCreateImageView(c.device(), &vci, nullptr, &view));
}

Image& Image::operator=(Image&& o) noexcept
{
    std::swap(ctx, o.ctx), std::swap(image, o.image), std::swap(memory, o.memory), std::swap(view, o.view);
    return *this;
}

Image::~Image()
{
    if (!ctx) return;
    vkDestroyImageView(ctx->device(), view, nullptr);
    vkDestroyImage(ctx->device(), image, nullptr);
    vkFreeMemory(ctx->device(), memory, nullptr);
}

VkShaderModule make_shader(VkDevice device, const uint32_t* code, size_t bytes)
{
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = bytes;
    ci.pCode = code;
    VkShaderModule m;
    VK_CHECK(vkCreateShaderModule(device, &ci, nullptr, &m));
    return m;
}

ProbeOutcome probe_vulkan()
{
    ProbeOutcome out;
    try {
        Context ctx;
        out.ok = true;
        out.device = ctx.info();
    } catch (const RenderError& e) {
        out.error = e.what();
    }
    return out;
}

bool may_have_gpu()
{
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists("/dev/dxg", ec)) return true;
    for (const char* dir : {"/dev/dri", "/dev"}) {
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            const std::string name = it->path().filename().string();
            if (name.rfind("renderD", 0) == 0 || name.rfind("nvidia", 0) == 0) return true;
        }
        ec.clear();
    }
    return false;
}

namespace {

std::string one_line(std::string s)
{
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}

} // namespace

ProbeApart::ProbeApart()
{
    int fd[2];
    if (pipe2(fd, O_CLOEXEC) != 0) return; // answered in process
    const pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]), close(fd[1]);
        return;
    }
    if (pid == 0) {
        // The child: nothing of the parent's state is run down (_exit: no destructors, no
        // atexit handlers, no stdio buffers written twice).
        close(fd[0]);
        const ProbeOutcome p = probe_vulkan();
        const std::string msg = std::to_string(int(p.ok)) + "\n" + std::to_string(int(p.device.is_gpu)) + "\n" +
                                std::to_string(int(p.device.float64)) + "\n" + one_line(p.device.name) + "\n" +
                                one_line(p.device.type) + "\n" + one_line(p.device.api_version) + "\n" +
                                one_line(p.error) + "\n";
        for (size_t at = 0; at < msg.size();) {
            const ssize_t n = write(fd[1], msg.data() + at, msg.size() - at);
            if (n <= 0) _exit(1);
            at += size_t(n);
        }
        _exit(0);
    }
    close(fd[1]);
    pid_ = int(pid), fd_ = fd[0];
}

ProbeApart::~ProbeApart()
{
    if (pid_ < 0 || answered_) return;
    close(fd_);
    kill(pid_t(pid_), SIGKILL);
    while (waitpid(pid_t(pid_), nullptr, 0) < 0 && errno == EINTR) {
    }
}

const ProbeOutcome& ProbeApart::answer()
{
    if (answered_) return outcome_;
    answered_ = true;
    if (pid_ < 0) return outcome_ = probe_vulkan();
    std::string msg;
    char buf[512];
    for (ssize_t n; (n = read(fd_, buf, sizeof buf)) != 0;) {
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) break;
        msg.append(buf, size_t(n));
    }
    close(fd_);
    int status = 0;
    while (waitpid(pid_t(pid_), &status, 0) < 0 && errno == EINTR) {
    }
    ProbeOutcome& out = outcome_;
    std::istringstream in(msg);
    std::string ok, gpu, f64;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !std::getline(in, ok) || !std::getline(in, gpu) ||
        !std::getline(in, f64) || !std::getline(in, out.device.name) || !std::getline(in, out.device.type) ||
        !std::getline(in, out.device.api_version) || !std::getline(in, out.error)) {
        out = {};
        out.error = WIFSIGNALED(status) ? "the Vulkan driver crashed (signal " + std::to_string(WTERMSIG(status)) + ")"
                                        : "the Vulkan probe did not answer";
        return out;
    }
    out.ok = ok == "1", out.device.is_gpu = gpu == "1", out.device.float64 = f64 == "1";
    return out;
}

ProbeOutcome probe_vulkan_apart() { return ProbeApart().answer(); }

} // namespace meshoffset::render
