// Vulkan faults: running out of device memory is one clear line naming what was being
// allocated, exit 1, no output file and an existing one untouched, validation-clean (nothing leaked at
// device destruction); a lost device is one line naming the stage. A budget (IMPASTO_GPU_MEMORY_BUDGET_MB)
// and an injected loss (IMPASTO_FAULT_DEVICE_LOST_AT) make both happen on any device.
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "gpu/check.hpp"
#include "gpu/context.hpp"
#include "gpu/resources.hpp"
#include "io/frame_source.hpp"
#include "support/gpu_test.hpp"
#include "support/run_cli.hpp"

namespace impasto {
namespace {

namespace fs = std::filesystem;
using testing::freshDir;
using testing::lineCount;
using testing::readFile;
using testing::runImpasto;

std::string q(const fs::path& p) { return testing::quoted(p); }

class OutOfMemory : public ::testing::TestWithParam<const char*> {};

TEST_P(OutOfMemory, ASmallBudgetFailsWithOneLineAndLeavesTheOutputAlone) {
    const fs::path dir = freshDir(std::string("oom_") + GetParam());
    { std::ofstream(dir / "out.png") << "keep me"; }
    ::setenv("IMPASTO_GPU_MEMORY_BUDGET_MB", "8", 1);
    auto r = runImpasto("paint " + q(testing::photoPath("fruits.jpg")) + " " + q(dir / "out.png") + " --style " +
                        GetParam() + " --size 1024x768 --quiet");
    ::unsetenv("IMPASTO_GPU_MEMORY_BUDGET_MB");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;  // validation is on: a leaked object would add lines
    EXPECT_NE(r.err.find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("budget 8 MiB"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("for '"), std::string::npos) << "names what was being allocated: " << r.err;
    EXPECT_EQ(readFile(dir / "out.png"), "keep me");
    size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
    EXPECT_EQ(entries, 1u) << "a temporary file was left behind";
    // The same run with room to spare paints.
    ::setenv("IMPASTO_GPU_MEMORY_BUDGET_MB", "512", 1);
    auto ok = runImpasto("paint " + q(testing::photoPath("fruits.jpg")) + " " + q(dir / "ok.png") + " --style " +
                         GetParam() + " --size 320x240 --quiet");
    ::unsetenv("IMPASTO_GPU_MEMORY_BUDGET_MB");
    EXPECT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_TRUE(fs::exists(dir / "ok.png"));
}

INSTANTIATE_TEST_SUITE_P(Styles, OutOfMemory, ::testing::Values("curly", "impressionist"));

TEST(OutOfMemory, ABadBudgetIsRefused) {
    ::setenv("IMPASTO_GPU_MEMORY_BUDGET_MB", "lots", 1);
    auto r = runImpasto("paint " + q(testing::photoPath("fruits.jpg")) + " " + q(freshDir("oom_bad") / "x.png"));
    ::unsetenv("IMPASTO_GPU_MEMORY_BUDGET_MB");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("IMPASTO_GPU_MEMORY_BUDGET_MB"), std::string::npos) << r.err;
}

// A lost device (injected: IMPASTO_FAULT_DEVICE_LOST_AT=N fails the N-th submission on) is one line
// naming the stage, not a hang or a crash; a clip keeps the frames painted before it.
TEST(DeviceLost, AStillFailsWithOneLineNamingTheStage) {
    const fs::path dir = freshDir("lost_still");
    ::setenv("IMPASTO_FAULT_DEVICE_LOST_AT", "1", 1);
    auto r = runImpasto("paint " + q(testing::photoPath("fruits.jpg")) + " " + q(dir / "out.png") + " --size 160x120");
    ::unsetenv("IMPASTO_FAULT_DEVICE_LOST_AT");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("submitting to the GPU ("), std::string::npos) << "names the stage: " << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.png"));
}

TEST(DeviceLost, AClipKeepsTheFramesPaintedBeforeIt) {
    const fs::path dir = freshDir("lost_clip");
    ::setenv("IMPASTO_FAULT_DEVICE_LOST_AT", "8", 1);
    auto r = runImpasto("paint " + q(testing::photoPath("vtest.avi")) + " " + q(dir / "out.avi") +
                        " --size 160x120 --frames 10 --quiet");
    ::unsetenv("IMPASTO_FAULT_DEVICE_LOST_AT");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("VK_ERROR_DEVICE_LOST"), std::string::npos) << r.err;
    const size_t at = r.err.find("wrote the ");
    ASSERT_NE(at, std::string::npos) << r.err;
    const int kept = std::atoi(r.err.c_str() + at + 10);
    EXPECT_GE(kept, 1) << r.err;
    EXPECT_LT(kept, 10) << r.err;
    auto source = FrameSource::open((dir / "out.avi").string());
    cv::Mat f;
    int n = 0;
    while (source->read(f)) ++n;
    EXPECT_EQ(n, kept) << "the file holds exactly the frames the message counts";
}

// The ledger gives back what buffers and images free, so a long run does not drift into its budget.
TEST(OutOfMemory, TheLedgerBalancesAndABudgetRefusesInProcess) {
    const uint64_t messages = gpu::Context::validationMessageCount();
    gpu::ContextOptions options;
    options.validation = true;
    options.memoryBudgetBytes = 4ull << 20;
    gpu::Context ctx(options);
    const uint64_t start = ctx.memoryLedger().used();
    {
        gpu::Buffer a(ctx, 1 << 20, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, gpu::MemoryUse::Device, "a");
        gpu::Image img(ctx, 256, 256, 1, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT, "img");
        EXPECT_GE(ctx.memoryLedger().used(), start + (1u << 20) + 256u * 256u * 4u);
        EXPECT_THROW(gpu::Buffer(ctx, 8 << 20, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, gpu::MemoryUse::Device, "big"),
                     gpu::VulkanError);
    }
    EXPECT_EQ(ctx.memoryLedger().used(), start);
    EXPECT_EQ(gpu::Context::validationMessageCount(), messages);
}

}  // namespace
}  // namespace impasto
