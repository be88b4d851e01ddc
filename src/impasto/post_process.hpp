// Impasto as a post-process inside a host Vulkan engine (installed as <impasto/post_process.hpp>).
//
// The host hands over its device and queue once; each frame Impasto records its passes into the
// host's command buffer, from the host's composed frame to the host's output image. Impasto never
// submits, never waits on the GPU and never throws: every call returns a Result.
//
//   impasto::PostProcessDesc desc{};            // zero-initialised, then filled in
//   desc.instance = ...; desc.device = ...;     // the host's handles (see the fields below)
//   impasto::Result r = impasto::PostProcess::create(desc, post);
//   ...each frame, outside any render pass:
//   r = post->recordFrame(cmd, frameIndex, input, output);
//
// Requirements: Vulkan 1.2 or later with the synchronization2 and dynamicRendering features enabled
// (core in 1.3, or VK_KHR_synchronization2 + VK_KHR_dynamic_rendering on 1.2), a queue family with
// graphics and compute, an input image created with TRANSFER_SRC usage in a format that supports
// BLIT_SRC, an output image with TRANSFER_DST usage in a format that supports BLIT_DST.
//
// State after a record call: the input image is back in input.layout and the output image is in
// outputFinalLayout; both were last touched by transfers, and Impasto's final barrier makes those
// available to every later command (ALL_COMMANDS, MEMORY_READ | MEMORY_WRITE). Bound pipelines,
// descriptor sets, push constants, viewport and scissor of the command buffer are left undefined.
#pragma once

#include <cstdint>
#include <memory>

#include <vulkan/vulkan.h>

#include "impasto/export.hpp"
#include "impasto/image_ref.hpp"

namespace impasto {

// What kind of failure a call had, for a host to branch on; the message is for people.
enum class Status : uint32_t {
    Ok = 0,
    InvalidArgument = 1,  // a field or argument the call cannot take: a null handle, an empty extent, an
                          // unknown preset, configJson that does not parse
    WrongOrder = 2,       // a call out of sequence: a frameIndex out of order, recordPaint before its
                          // recordAnalysis, the call of the other Latency
    MissingFeature = 3,   // the host's device lacks what Impasto needs: its Vulkan version, a feature, a
                          // queue with graphics and compute, blits of an image's format
    OutOfMemory = 4,      // host or device memory ran out
    DeviceLost = 5,
    VulkanFailure = 6,    // another Vulkan error: vkResult says which
    Internal = 7,         // anything else
};

// A call's outcome: its Status, the VkResult behind it (VK_ERROR_INITIALIZATION_FAILED for errors that
// are not Vulkan's) and one readable line naming the problem ("" on success).
struct Result {
    Status status = Status::Ok;
    VkResult vkResult = VK_SUCCESS;
    char message[256] = {};

    bool ok() const { return status == Status::Ok; }
    explicit operator bool() const { return ok(); }
};

enum class PaintStyle : uint32_t {
    Curly = 0,          // Chen, Turk, MacIntyre 2011: curly B-spline strokes along the tensor field
    Impressionist = 1,  // Litwinowicz 1997: short clipped strokes moved by optical flow
};

// Where the CPU stages (tracking, warping, tracing) sit between the GPU analysis and the painting.
enum class Latency : uint32_t {
    // One recordFrame() per frame and the host never waits: the strokes' shapes come from the newest
    // frame whose analysis the GPU has finished (frame n-1 on a GPU that keeps up, never older than
    // n - framesInFlight), their colours are sampled on the GPU from frame n itself. Those colours are
    // the frame's, without the running colour average the CPU keeps (colourSmoothing): a moving object
    // keeps its colour, a noisy still shows its noise. Until the first analysis is back (at most
    // framesInFlight frames) the input passes through unpainted.
    Pipelined = 0,
    // recordAnalysis(), then the host submits and waits for that command buffer, then recordPaint():
    // shapes from frame n and colours sampled from it on the CPU (through the running colour average,
    // exactly as the CLI paints), at the cost of a GPU round trip inside the frame.
    Synchronous = 1,
};

struct PostProcessDesc {
    // The host's Vulkan objects. Impasto keeps them for its lifetime and never destroys them.
    VkInstance instance;
    VkPhysicalDevice physicalDevice;
    VkDevice device;
    uint32_t queueFamily;  // must support graphics and compute
    VkQueue queue;         // recorded command buffers are meant for this queue
    uint32_t apiVersion;   // the version the device was created with (VK_API_VERSION_1_2 or later)
    // The VkPhysicalDeviceFeatures2 chain the device was created with (its pNext may hold
    // VkPhysicalDeviceVulkan12/13Features or the synchronization2 / dynamic rendering structs).
    const VkPhysicalDeviceFeatures2* enabledFeatures;
    PFN_vkGetInstanceProcAddr getInstanceProcAddr;
    PFN_vkGetDeviceProcAddr getDeviceProcAddr;

    // The painting's size. Inputs and outputs of other extents are scaled by a linear blit.
    VkExtent2D maxExtent;
    uint32_t framesInFlight;  // 0 means 2: the host's ring of command buffers
    uint32_t cpuThreads;      // threads for the CPU stages, the caller's included: 0 = the cores, at most 8

    PaintStyle style;
    const char* preset;      // null or "" = the style's default; else a name of `impasto config --list`
    const char* configJson;  // null or a JSON object of parameters over the preset (the CLI's --config format)
    uint32_t seed;           // the strokes' jitter; the same seed and frames give the same painting
    Latency latency;
};

// What the last record call did on the CPU.
struct FrameStats {
    bool painted = false;        // false: no analysis was back yet (the first frames), the input passed through
    uint64_t shapeFrame = 0;     // the frame whose analysis shaped the strokes that were painted
    double cpuMs = 0;            // tracking + warping + tracing + quad upload inside the call
    double recordMs = 0;         // the whole call, recording included (after recordPaint: both calls)
    uint32_t strokes = 0;
    uint32_t quads = 0;
};

class IMPASTO_API PostProcess {
public:
    // On failure out stays empty and the Result says why.
    static Result create(const PostProcessDesc& desc, std::unique_ptr<PostProcess>& out);
    // The host must have finished every command buffer Impasto recorded into (vkDeviceWaitIdle).
    ~PostProcess();
    PostProcess(const PostProcess&) = delete;
    PostProcess& operator=(const PostProcess&) = delete;

    // Latency::Pipelined. frameIndex counts up by one per frame from 0. When it records frame n, the
    // host has waited for the command buffer of frame n - framesInFlight (the usual frames-in-flight
    // fence), so Impasto may reuse that frame's buffers. Command buffers are submitted in frame order.
    Result recordFrame(VkCommandBuffer cmd, uint64_t frameIndex, const ImageRef& input, const ImageRef& output,
                       VkImageLayout outputFinalLayout);

    // Latency::Synchronous: recordAnalysis for frame n, the host submits it and waits for it, then
    // recordPaint for the same n (into the same or another command buffer).
    Result recordAnalysis(VkCommandBuffer cmd, uint64_t frameIndex, const ImageRef& input);
    Result recordPaint(VkCommandBuffer cmd, uint64_t frameIndex, const ImageRef& output,
                       VkImageLayout outputFinalLayout);

    // The next frame starts a new painting (after a cut the host knows of; Impasto also finds cuts
    // itself). Frame numbers go on counting.
    void reset();

    FrameStats lastFrameStats() const;
    // "llvmpipe (LLVM 15.0.6, 256 bits)" and the like, and the driver, for logs; lives as long as this.
    const char* deviceDescription() const;

    struct Impl;

private:
    explicit PostProcess(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace impasto
