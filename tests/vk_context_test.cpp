// A missing Vulkan device is a failure, not a skip: CI has lavapipe from the set-up script.

#include <cerrno>
#include <fstream>
#include <string>

#include <sys/wait.h>

#include <gtest/gtest.h>

#include "vk_context.h"

TEST(VkContext, FindsADevice)
{
    const auto probe = meshoffset::render::probe_vulkan();
    ASSERT_TRUE(probe.ok) << probe.error;
    EXPECT_FALSE(probe.device.name.empty());
    EXPECT_NE(probe.device.type, "other");
}

namespace {

//! Whether a Vulkan driver (an ICD such as Mesa's libvulkan_lvp.so, not the loader) is mapped.
bool driver_mapped()
{
    std::ifstream maps("/proc/self/maps");
    for (std::string line; std::getline(maps, line);)
        if (line.find("libvulkan_") != std::string::npos || line.find("libLLVM") != std::string::npos) return true;
    return false;
}

} // namespace

TEST(VkContext, TheProbeApartAnswersAsInProcessAndLeavesNoDriverHere)
{
    const bool before = driver_mapped();
    const auto apart = meshoffset::render::probe_vulkan_apart();
    // Run alone (as ctest runs each test), nothing has loaded a driver here before: the child did.
    if (!before) {
        EXPECT_FALSE(driver_mapped());
    }
    const auto here = meshoffset::render::probe_vulkan();
    ASSERT_EQ(apart.ok, here.ok) << apart.error << " / " << here.error;
    EXPECT_EQ(apart.device.name, here.device.name);
    EXPECT_EQ(apart.device.type, here.device.type);
    EXPECT_EQ(apart.device.api_version, here.device.api_version);
    EXPECT_EQ(apart.device.is_gpu, here.device.is_gpu);
    EXPECT_EQ(apart.device.float64, here.device.float64);
    EXPECT_EQ(apart.error, here.error);
    if (!before) {
        EXPECT_TRUE(driver_mapped()); // the check above can see a driver
    }
}

TEST(VkContext, AProbeBegunEarlyAnswersOnceAndOneNeverAskedLeavesNoChild)
{
    {
        meshoffset::render::ProbeApart probe;
        const meshoffset::render::ProbeOutcome& first = probe.answer();
        const meshoffset::render::ProbeOutcome& again = probe.answer();
        EXPECT_EQ(&first, &again);
        const auto apart = meshoffset::render::probe_vulkan_apart();
        EXPECT_EQ(first.ok, apart.ok);
        EXPECT_EQ(first.device.name, apart.device.name);
    }
    { meshoffset::render::ProbeApart unasked; } // killed and reaped with the object
    errno = 0;
    EXPECT_EQ(waitpid(-1, nullptr, WNOHANG), -1);
    EXPECT_EQ(errno, ECHILD); // no child left, running or a zombie
}

TEST(VkContext, NoGpuDeviceNodeMeansTheProbeFindsNoGpu)
{
    // --prefilter auto trusts may_have_gpu() to skip the probe: a GPU found where it says there
    // can be none would be a GPU left unused.
    const auto probe = meshoffset::render::probe_vulkan();
    ASSERT_TRUE(probe.ok) << probe.error;
    if (!meshoffset::render::may_have_gpu()) {
        EXPECT_FALSE(probe.device.is_gpu) << probe.device.name << " (" << probe.device.type << ")";
    }
}
