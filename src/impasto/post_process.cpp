// The host-engine host of PaintStages: the same stages the own-device FramePainter drives, recorded
// into the host's command buffers. Nothing here submits or waits: a frame's analysis is read back
// into its slot's buffers and a VkEvent, set on the GPU after the copies, tells a later record call
// (polling, never waiting) that the slot's data is there.
#include "impasto/post_process.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/error.hpp"
#include "base/params.hpp"
#include "config/config.hpp"
#include "frame/frame_input.hpp"
#include "frame/frame_result.hpp"
#include "frame/gpu_frame.hpp"
#include "frame/paint_stages.hpp"
#include "gpu/barriers.hpp"
#include "gpu/check.hpp"
#include "gpu/handle.hpp"
#include "gpu/context.hpp"
#include "gpu/timestamps.hpp"
#include "paint/stroke_renderer.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {
namespace {

constexpr VkResult kNotVulkan = VK_ERROR_INITIALIZATION_FAILED;  // for errors Vulkan did not report

// An error of a kind other than a bad argument (which UsageError is).
struct CallError : Error {
    CallError(Status s, std::string message) : Error(std::move(message)), status(s) {}
    Status status;
};

Status statusOf(VkResult r) {
    switch (r) {
        case VK_ERROR_OUT_OF_HOST_MEMORY:
        case VK_ERROR_OUT_OF_DEVICE_MEMORY: return Status::OutOfMemory;
        case VK_ERROR_DEVICE_LOST: return Status::DeviceLost;
        case VK_ERROR_FEATURE_NOT_PRESENT:
        case VK_ERROR_EXTENSION_NOT_PRESENT:
        case VK_ERROR_FORMAT_NOT_SUPPORTED:
        case VK_ERROR_INCOMPATIBLE_DRIVER: return Status::MissingFeature;
        default: return Status::VulkanFailure;
    }
}

Result failed(Status status, VkResult vkResult, const char* call, const char* what) {
    Result r;
    r.status = status;
    r.vkResult = vkResult;
    std::snprintf(r.message, sizeof r.message, "%s: %s", call, what);
    return r;
}

// Runs f, turning whatever it throws into a Result: the boundary of the embedding API.
template <class F>
Result guarded(const char* call, F&& f) {
    try {
        f();
        return {};
    } catch (const gpu::VulkanError& e) {
        return failed(statusOf(e.result()), e.result(), call, e.what());
    } catch (const std::bad_alloc&) {
        return failed(Status::OutOfMemory, VK_ERROR_OUT_OF_HOST_MEMORY, call, "out of host memory");
    } catch (const CallError& e) {
        return failed(e.status, kNotVulkan, call, e.what());
    } catch (const UsageError& e) {
        return failed(Status::InvalidArgument, kNotVulkan, call, e.what());
    } catch (const std::exception& e) {
        return failed(Status::Internal, kNotVulkan, call, e.what());
    }
}

[[noreturn]] void wrongOrder(const std::string& what) { throw CallError(Status::WrongOrder, what); }

PaintParams resolveParams(const PostProcessDesc& desc) {
    PaintParams p = presetParams(desc.preset && *desc.preset ? desc.preset : "default");
    if (desc.style == PaintStyle::Impressionist) p.style = Style::Impressionist;
    if (desc.configJson && *desc.configJson) {
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(desc.configJson);
        } catch (const nlohmann::json::parse_error& e) {
            throw UsageError(std::string("configJson is not valid JSON: ") + e.what());
        }
        p = paramsFromJson(j, p);
    }
    p.style = desc.style == PaintStyle::Impressionist ? Style::Impressionist : Style::Curly;
    p.seed = desc.seed;
    return p;
}

bool formatSupports(const gpu::Context& ctx, VkFormat format, VkFormatFeatureFlags needed) {
    VkFormatProperties props{};
    ctx.vk().GetPhysicalDeviceFormatProperties(ctx.physicalDevice(), format, &props);
    return (props.optimalTilingFeatures & needed) == needed;
}

}  // namespace

struct PostProcess::Impl {
    Latency latency = Latency::Pipelined;
    uint32_t slots = 2;
    PaintParams params;
    std::unique_ptr<gpu::Context> ctx;
    std::unique_ptr<WorkerPool> pool;  // the CPU stages' threads, this PostProcess's own
    std::string deviceDescription;  // what deviceDescription() hands out
    std::vector<std::unique_ptr<gpu::GpuTimer>> timers;  // per slot: a pool is reset only once its frame is done
    std::unique_ptr<FrameInput> input;
    std::unique_ptr<PaintStages> stages;
    std::unique_ptr<StrokeRenderer> renderer;
    std::vector<gpu::EventHandle> analysed;  // per slot: set by the GPU once the slot's analysis is read back

    uint64_t nextFrame = 0;                 // the frameIndex the next frame must have
    uint64_t paintingStart = 0;             // the first frame of the current painting (after reset())
    std::optional<uint64_t> shaped;         // the newest frame whose analysis became strokes
    uint32_t strokes = 0;                   // ... and its stroke count
    std::optional<uint64_t> analysisFrame;  // synchronous mode: analysed, not painted yet
    QuadBatch quads;                        // the strokes of `shaped`, redrawn until newer ones come
    FrameStats stats;

    void checkImage(const ImageRef& image, const char* what, VkFormatFeatureFlags needed) const {
        const std::string name(what);
        if (!image.image) throw UsageError(name + ".image is VK_NULL_HANDLE");
        if (image.extent.width == 0 || image.extent.height == 0) throw UsageError(name + ".extent is empty");
        if (!formatSupports(*ctx, image.format, needed))
            throw CallError(Status::MissingFeature, name + ".format " + std::to_string(int(image.format)) + " cannot be " +
                             (needed & VK_FORMAT_FEATURE_BLIT_SRC_BIT ? "blitted from" : "blitted to") +
                             " on this device");
    }

    void checkInput(VkCommandBuffer cmd, const ImageRef& in) const {
        if (!cmd) throw UsageError("the command buffer is VK_NULL_HANDLE");
        checkImage(in, "input", VK_FORMAT_FEATURE_BLIT_SRC_BIT);
        if (in.layout == VK_IMAGE_LAYOUT_UNDEFINED || in.layout == VK_IMAGE_LAYOUT_PREINITIALIZED)
            throw UsageError("input.layout is UNDEFINED: the composed frame must hold its pixels");
    }

    void checkOutput(VkCommandBuffer cmd, const ImageRef& out, VkImageLayout finalLayout) const {
        if (!cmd) throw UsageError("the command buffer is VK_NULL_HANDLE");
        checkImage(out, "output", VK_FORMAT_FEATURE_BLIT_DST_BIT);
        if (finalLayout == VK_IMAGE_LAYOUT_UNDEFINED || finalLayout == VK_IMAGE_LAYOUT_PREINITIALIZED)
            throw UsageError("outputFinalLayout must be a layout the painting can be read in");
    }

    void checkOrder(uint64_t frameIndex) const {
        if (frameIndex != nextFrame)
            wrongOrder("frameIndex " + std::to_string(frameIndex) + " is out of order: expected " +
                             std::to_string(nextFrame));
    }

    // The host-side reset of the slot's event: its previous frame is finished (the host waited for it).
    void recordAnalysis(VkCommandBuffer cmd, gpu::GpuTimer& timer, const ImageRef& in, uint32_t slot) {
        gpu::check(ctx->vk().ResetEvent(ctx->device(), analysed[slot].get()), "resetting the analysis event");
        input->recordFromImage(cmd, timer, in, slot);
        stages->recordAnalysis(cmd, timer, slot);
        // Every readback copy (the frame's pixels, the fields) is done and visible to the host.
        VkMemoryBarrier2 toHost = gpu::memoryBarrier(VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                     VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
        VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dep.memoryBarrierCount = 1;
        dep.pMemoryBarriers = &toHost;
        ctx->fn().cmdSetEvent2(cmd, analysed[slot].get(), &dep);
    }

    // The CPU stages on the analysis of `frame` (finished), and its quads into `slot`'s instance buffer.
    void shape(uint64_t frame, uint32_t slot) {
        const auto t0 = std::chrono::steady_clock::now();
        UsePool use(*pool);
        const uint32_t from = uint32_t(frame % slots);
        cv::Mat rgb = input->pixels(from);
        FrameResult result;
        stages->beginCpu(rgb, result);
        quads = stages->finishCpu(rgb, from, result);
        shaped = frame;
        renderer->setQuads(quads, slot);
        stats.cpuMs = msSince(t0);
        strokes = uint32_t(result.strokeCount());
    }

    Style style() const { return params.style; }

    // The newest frame before `frame` whose analysis is finished and not yet shaped: the one in the slot
    // being reused (the host waited for it) or any later one whose event the GPU has set.
    std::optional<uint64_t> newestAnalysed(uint64_t frame) const {
        const uint64_t oldest = std::max(paintingStart, frame >= slots ? frame - slots : 0);
        for (uint64_t k = frame; k-- > oldest;) {
            if (shaped && k <= *shaped) break;
            const bool waitedFor = frame >= slots && k == frame - slots;
            if (waitedFor || ctx->vk().GetEventStatus(ctx->device(), analysed[k % slots].get()) == VK_EVENT_SET) return k;
        }
        return std::nullopt;
    }
};

PostProcess::PostProcess(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PostProcess::~PostProcess() = default;

Result PostProcess::create(const PostProcessDesc& desc, std::unique_ptr<PostProcess>& out) {
    out.reset();
    auto impl = std::make_unique<Impl>();
    Result r = guarded("PostProcess::create", [&] {
        if (!desc.device) throw UsageError("PostProcessDesc.device is VK_NULL_HANDLE: hand over the host's VkDevice");
        if (desc.maxExtent.width == 0 || desc.maxExtent.height == 0)
            throw UsageError("PostProcessDesc.maxExtent is empty");
        if (desc.latency != Latency::Pipelined && desc.latency != Latency::Synchronous)
            throw UsageError("PostProcessDesc.latency is not a Latency");
        if (desc.style != PaintStyle::Curly && desc.style != PaintStyle::Impressionist)
            throw UsageError("PostProcessDesc.style is not a PaintStyle");
        impl->latency = desc.latency;
        impl->slots = desc.framesInFlight ? desc.framesInFlight : 2;
        if (impl->slots > 8) throw UsageError("PostProcessDesc.framesInFlight is over 8");
        impl->params = resolveParams(desc);

        gpu::HostDevice host{desc.instance,  desc.physicalDevice,  desc.device,          desc.queueFamily,
                             desc.queue,     desc.apiVersion,      desc.enabledFeatures, desc.getInstanceProcAddr,
                             desc.getDeviceProcAddr};
        if (!desc.instance || !desc.physicalDevice || !desc.queue)
            throw UsageError("PostProcessDesc.instance, physicalDevice and queue must all be the host's handles");
        if (!desc.getInstanceProcAddr || !desc.getDeviceProcAddr)
            throw UsageError("PostProcessDesc.getInstanceProcAddr and getDeviceProcAddr must be the host's");
        try {
            impl->ctx = std::make_unique<gpu::Context>(host);
        } catch (const gpu::VulkanError&) {
            throw;
        } catch (const Error& e) {
            // What the adopted device lacks: its version, features or queue family.
            throw CallError(Status::MissingFeature, e.what());
        }
        impl->deviceDescription = impl->ctx->deviceName() + " (" + impl->ctx->driverDescription() + ")";
        impl->pool = std::make_unique<WorkerPool>(desc.cpuThreads);
        const uint32_t limit = impl->ctx->properties().limits.maxImageDimension2D;
        if (desc.maxExtent.width > limit || desc.maxExtent.height > limit)
            throw UsageError("PostProcessDesc.maxExtent " + std::to_string(desc.maxExtent.width) + "x" +
                             std::to_string(desc.maxExtent.height) + " is over the device's maxImageDimension2D " +
                             std::to_string(limit));
        const gpu::Context& ctx = *impl->ctx;
        for (uint32_t s = 0; s < impl->slots; ++s) impl->timers.push_back(std::make_unique<gpu::GpuTimer>(ctx, 32));
        impl->input = std::make_unique<FrameInput>(ctx, desc.maxExtent.width, desc.maxExtent.height, impl->slots);
        impl->stages = makePaintStages(ctx, *impl->input, impl->params, impl->slots);
        impl->renderer = makeStrokeRenderer(ctx, *impl->input, impl->params, impl->slots);
        // The pipelined mode paints with the colours of the frame it records (recordFrame).
        if (impl->latency == Latency::Pipelined) impl->renderer->prepareLiveColours();
        for (uint32_t s = 0; s < impl->slots; ++s) {
            VkEventCreateInfo info{VK_STRUCTURE_TYPE_EVENT_CREATE_INFO};
            gpu::EventHandle e(ctx);
            gpu::check(ctx.vk().CreateEvent(ctx.device(), &info, nullptr, e.out()), "creating the analysis event");
            impl->analysed.push_back(std::move(e));
        }
    });
    if (r) out.reset(new PostProcess(std::move(impl)));
    return r;
}

Result PostProcess::recordFrame(VkCommandBuffer cmd, uint64_t frameIndex, const ImageRef& input,
                                const ImageRef& output, VkImageLayout outputFinalLayout) {
    Impl& m = *impl_;
    return guarded("PostProcess::recordFrame", [&] {
        const auto t0 = std::chrono::steady_clock::now();
        if (m.latency != Latency::Pipelined)
            wrongOrder("this PostProcess was created Latency::Synchronous: use recordAnalysis and recordPaint");
        m.checkOrder(frameIndex);
        m.checkInput(cmd, input);
        m.checkOutput(cmd, output, outputFinalLayout);
        const uint32_t slot = uint32_t(frameIndex % m.slots);
        m.stats = {};
        // Shapes from the newest finished analysis; colours sampled from this frame on the GPU.
        if (auto ready = m.newestAnalysed(frameIndex)) m.shape(*ready, slot);
        else if (m.shaped) m.renderer->setQuads(m.quads, slot);

        gpu::GpuTimer& timer = *m.timers[slot];
        timer.reset(cmd);
        m.recordAnalysis(cmd, timer, input, slot);
        if (m.shaped) {
            m.renderer->record(cmd, timer, m.params.canvas, slot, true);
            m.renderer->recordBlitTo(cmd, timer, output, outputFinalLayout);
            m.stats.painted = true;
            m.stats.shapeFrame = *m.shaped;
            m.stats.strokes = m.strokes;
            m.stats.quads = uint32_t(m.quads.quads.size());
        } else {
            // The first frame: no analysis is back yet, so the frame passes through unpainted.
            m.input->recordBlitTo(cmd, timer, output, outputFinalLayout);
        }
        ++m.nextFrame;
        m.stats.recordMs = msSince(t0);
    });
}

Result PostProcess::recordAnalysis(VkCommandBuffer cmd, uint64_t frameIndex, const ImageRef& input) {
    Impl& m = *impl_;
    return guarded("PostProcess::recordAnalysis", [&] {
        const auto t0 = std::chrono::steady_clock::now();
        if (m.latency != Latency::Synchronous)
            wrongOrder("this PostProcess was created Latency::Pipelined: use recordFrame");
        if (m.analysisFrame)
            wrongOrder("recordAnalysis twice: frame " + std::to_string(*m.analysisFrame) +
                       " is analysed but not painted yet");
        m.checkOrder(frameIndex);
        m.checkInput(cmd, input);
        const uint32_t slot = uint32_t(frameIndex % m.slots);
        gpu::GpuTimer& timer = *m.timers[slot];
        timer.reset(cmd);
        m.recordAnalysis(cmd, timer, input, slot);
        m.analysisFrame = frameIndex;
        m.stats = {};
        m.stats.recordMs = msSince(t0);
    });
}

Result PostProcess::recordPaint(VkCommandBuffer cmd, uint64_t frameIndex, const ImageRef& output,
                                VkImageLayout outputFinalLayout) {
    Impl& m = *impl_;
    return guarded("PostProcess::recordPaint", [&] {
        const auto t0 = std::chrono::steady_clock::now();
        if (m.latency != Latency::Synchronous)
            wrongOrder("this PostProcess was created Latency::Pipelined: use recordFrame");
        if (!m.analysisFrame || *m.analysisFrame != frameIndex)
            wrongOrder("recordPaint for frame " + std::to_string(frameIndex) +
                       " before its recordAnalysis (and the host's wait for it)");
        m.checkOutput(cmd, output, outputFinalLayout);
        const uint32_t slot = uint32_t(frameIndex % m.slots);
        if (m.ctx->vk().GetEventStatus(m.ctx->device(), m.analysed[slot].get()) != VK_EVENT_SET)
            wrongOrder("recordPaint for frame " + std::to_string(frameIndex) +
                       ": its analysis has not finished on the GPU (submit it and wait for it first)");
        const double recordAnalysisMs = m.stats.recordMs;
        m.stats = {};
        m.shape(frameIndex, slot);
        gpu::GpuTimer& timer = *m.timers[slot];  // its analysis use is finished: the host waited
        timer.reset(cmd);
        m.renderer->record(cmd, timer, m.params.canvas, slot, false);
        m.renderer->recordBlitTo(cmd, timer, output, outputFinalLayout);
        m.analysisFrame.reset();
        ++m.nextFrame;
        m.stats.painted = true;
        m.stats.shapeFrame = frameIndex;
        m.stats.strokes = m.strokes;
        m.stats.quads = uint32_t(m.quads.quads.size());
        m.stats.recordMs = recordAnalysisMs + msSince(t0);
    });
}

void PostProcess::reset() {
    impl_->stages->reset();
    impl_->paintingStart = impl_->nextFrame;
    impl_->shaped.reset();
    impl_->analysisFrame.reset();
}

FrameStats PostProcess::lastFrameStats() const { return impl_->stats; }

const char* PostProcess::deviceDescription() const { return impl_->deviceDescription.c_str(); }

}  // namespace impasto
