// The Vulkan plumbing: device choice, errors that carry their VkResult, timestamps, and the
// validation canary itself (it must notice a real validation error).
#include <gtest/gtest.h>

#include "gpu/check.hpp"
#include "gpu/commands.hpp"
#include "gpu/resources.hpp"
#include "gpu/timestamps.hpp"
#include "support/gpu_test.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

TEST_F(GpuTest, CreatesADeviceWithValidation) {
    EXPECT_TRUE(ctx().validationEnabled());
    EXPECT_GE(ctx().properties().apiVersion, uint32_t(VK_API_VERSION_1_2));
    EXPECT_FALSE(ctx().deviceName().empty());
    EXPECT_NE(ctx().fn().cmdPipelineBarrier2, nullptr);
}

TEST_F(GpuTest, CanaryCountsARealValidationError) {
    uint64_t before = gpu::Context::validationMessageCount();
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = 0;  // VUID-VkBufferCreateInfo-size-00912
    info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkResult r = vkCreateBuffer(ctx().device(), &info, nullptr, &buffer);
    if (r == VK_SUCCESS && buffer) vkDestroyBuffer(ctx().device(), buffer, nullptr);
    uint64_t seen = gpu::Context::validationMessageCount() - before;
    EXPECT_GE(seen, 1u) << "the debug messenger did not report an invalid vkCreateBuffer";
    // This test made the error on purpose; let the fixture's check see a clean slate.
    SetUp();
}

TEST_F(GpuTest, SynchronizationValidationIsOn) {
    // A copy writes a buffer and a second copy reads it with no barrier between: a read-after-write
    // hazard that only synchronization validation reports.
    uint64_t before = gpu::Context::validationMessageCount();
    {
        gpu::Buffer a(ctx(), 4096, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                      gpu::MemoryUse::Device, "hazard a");
        gpu::Buffer b(ctx(), 4096, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                      gpu::MemoryUse::Device, "hazard b");
        gpu::CommandRecorder rec(ctx());
        VkCommandBuffer cmd = rec.begin();
        vkCmdFillBuffer(cmd, a.handle(), 0, VK_WHOLE_SIZE, 1u);
        VkBufferCopy copy{0, 0, 4096};
        vkCmdCopyBuffer(cmd, a.handle(), b.handle(), 1, &copy);
        rec.submitAndWait("hazard test");
    }
    EXPECT_GE(gpu::Context::validationMessageCount() - before, 1u) << "no SYNC-HAZARD reported";
    SetUp();
}

TEST_F(GpuTest, UnknownDeviceIsAUsageError) {
    gpu::ContextOptions o;
    o.device = "no-such-gpu-anywhere";
    try {
        gpu::Context other(o);
        FAIL() << "a device that does not exist was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.exitCode(), 2);
        EXPECT_NE(std::string(e.what()).find("no-such-gpu-anywhere"), std::string::npos) << e.what();
    }
}

// A presenter's needs (impasto view): a device none of whose queues passes the test, or without a
// device extension asked for, is refused with one line that says why; one that passes is used.
TEST_F(GpuTest, APresentersQueueTestAndExtensionsPickTheDevice) {
    gpu::ContextOptions o;
    o.validation = true;
    int asked = 0;
    o.queueFilter = [&](VkInstance instance, VkPhysicalDevice device, uint32_t) {
        ++asked;
        return instance != VK_NULL_HANDLE && device != VK_NULL_HANDLE;
    };
    {
        gpu::Context accepted(o);
        EXPECT_GT(asked, 0);
    }
    o.queueFilter = [](VkInstance, VkPhysicalDevice, uint32_t) { return false; };
    try {
        gpu::Context refused(o);
        FAIL() << "a device without a queue that passes the test was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.exitCode(), 1);
        EXPECT_NE(std::string(e.what()).find("no Vulkan device can present to the window"), std::string::npos) << e.what();
    }
    o.queueFilter = nullptr;
    o.deviceExtensions = {"VK_IMPASTO_no_such_extension"};
    EXPECT_THROW(gpu::Context missing(o), Error);
}

TEST_F(GpuTest, VulkanErrorsNameTheResultAndTheStep) {
    gpu::VulkanError e(VK_ERROR_OUT_OF_DEVICE_MEMORY, "allocating the canvas");
    std::string msg = e.what();
    EXPECT_NE(msg.find("allocating the canvas"), std::string::npos);
    EXPECT_NE(msg.find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos);
    EXPECT_EQ(e.result(), VK_ERROR_OUT_OF_DEVICE_MEMORY);
}

TEST_F(GpuTest, ImagesBeyondTheDeviceLimitAreRefused) {
    uint32_t limit = ctx().properties().limits.maxImageDimension2D;
    try {
        gpu::Image too(ctx(), limit + 1, 4, 1, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_TRANSFER_SRC_BIT, "too wide");
        FAIL() << "an image wider than maxImageDimension2D was created";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(std::to_string(limit)), std::string::npos) << e.what();
    }
}

TEST_F(GpuTest, TimestampsMeasureAPass) {
    gpu::CommandRecorder rec(ctx());
    gpu::GpuTimer timer(ctx(), 4);
    gpu::Buffer a(ctx(), 1 << 20, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                  gpu::MemoryUse::Device, "a");
    VkCommandBuffer cmd = rec.begin();
    timer.reset(cmd);
    {
        gpu::TimedPass pass(ctx(), timer, cmd, "fill");
        vkCmdFillBuffer(cmd, a.handle(), 0, VK_WHOLE_SIZE, 7u);
    }
    rec.submitAndWait("timestamp test");
    auto results = timer.results();
    ASSERT_EQ(results.size(), 1u);
    EXPECT_EQ(results[0].first, "fill");
    EXPECT_GE(results[0].second, 0.0);
    EXPECT_LT(results[0].second, 10000.0);
}

}  // namespace
}  // namespace impasto
