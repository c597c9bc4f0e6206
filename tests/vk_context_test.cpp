// A missing Vulkan device is a failure, not a skip: CI has lavapipe from the set-up script.

#include <gtest/gtest.h>

#include "vk_context.h"

TEST(VkContext, FindsADevice)
{
    const auto probe = meshoffset::render::probe_vulkan();
    ASSERT_TRUE(probe.ok) << probe.error;
    EXPECT_FALSE(probe.device.name.empty());
    EXPECT_NE(probe.device.type, "other");
}
