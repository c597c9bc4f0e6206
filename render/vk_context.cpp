#include "vk_context.h"

#include <vector>

#include <vulkan/vulkan.h>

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

ProbeOutcome probe_vulkan()
{
    ProbeOutcome out;
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "meshoffset";
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    VkInstance instance = VK_NULL_HANDLE;
    if (VkResult r = vkCreateInstance(&ici, nullptr, &instance); r != VK_SUCCESS) {
        out.error = "vkCreateInstance failed (" + std::to_string(r) + "); is a Vulkan driver installed?";
        return out;
    }
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance, &n, devices.data());
    int best = -1, best_rank = 99;
    VkPhysicalDeviceProperties best_props{};
    for (uint32_t i = 0; i < n; ++i) {
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(devices[i], &props);
        if (device_rank(props.deviceType) < best_rank) {
            best = int(i), best_rank = device_rank(props.deviceType), best_props = props;
        }
    }
    if (best < 0) {
        out.error = "no Vulkan device found";
    } else {
        out.ok = true;
        out.device.name = best_props.deviceName;
        out.device.type = type_name(best_props.deviceType);
        out.device.is_gpu = best_rank <= 1;
        const uint32_t v = best_props.apiVersion;
        out.device.api_version = std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
                                 "." + std::to_string(VK_API_VERSION_PATCH(v));
    }
    vkDestroyInstance(instance, nullptr);
    return out;
}

} // namespace meshoffset::render
