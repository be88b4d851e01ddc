// A minimal host Vulkan engine for testing Impasto as a post-process, written against the
// Vulkan API only: it shares nothing with Impasto's own gpu::Context. It creates its own instance
// (Khronos validation with synchronization validation, and its own debug messenger that counts every
// warning and error), picks lavapipe (or the first Vulkan 1.3 device), creates a device with the 1.3
// features synchronization2 + dynamicRendering (and pipelineStatisticsQuery where supported) and one
// graphics + compute queue; it renders a lit cube over a video frame with dynamic rendering, runs a
// ring of command buffers with one fence per frame in flight, and reads images back.
//
// Errors throw std::runtime_error (this is test code; Impasto's own API never throws).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>
#include <vulkan/vulkan.h>

namespace impasto::testing::host {

// Every warning or error the host's messenger has seen, in this process (printed on stderr as they come).
uint64_t validationMessageCount();

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;  // host-visible, coherent buffers only
    VkDeviceSize size = 0;
};

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;  // none for an image with transfer usage only
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{};
};

class Engine {
public:
    explicit Engine(bool validation = true);
    ~Engine();
    Engine(const Engine&) = delete;
    Engine& operator=(const Engine&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physicalDevice() const { return physical_; }
    VkDevice device() const { return device_; }
    uint32_t queueFamily() const { return queueFamily_; }
    VkQueue queue() const { return queue_; }
    uint32_t apiVersion() const { return apiVersion_; }
    // The chain the device was created with: VkPhysicalDeviceFeatures2 -> VkPhysicalDeviceVulkan13Features.
    const VkPhysicalDeviceFeatures2* enabledFeatures() const { return &features2_; }
    const std::string& deviceName() const { return deviceName_; }
    VkCommandPool commandPool() const { return pool_; }

    Buffer createBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible);
    Image createImage(VkExtent2D extent, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect);
    void destroy(Buffer& b);
    void destroy(Image& i);

    VkCommandBuffer allocateCommandBuffer();
    void submit(VkCommandBuffer cmd, VkFence fence);  // vkQueueSubmit2, no semaphores
    void submitAndWait(VkCommandBuffer cmd);           // with a temporary fence

private:
    uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags wanted) const;

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    uint32_t queueFamily_ = 0;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t apiVersion_ = 0;
    std::string deviceName_;
    VkPhysicalDeviceMemoryProperties memory_{};
    VkPhysicalDeviceVulkan13Features features13_{};
    VkPhysicalDeviceFeatures2 features2_{};
    VkCommandPool pool_ = VK_NULL_HANDLE;
};

// framesInFlight command buffers and fences: begin(n) waits for frame n - count (the fence of its
// slot), resets and begins that slot's command buffer; end(n) ends and submits it with the fence.
class FrameRing {
public:
    FrameRing(Engine& engine, uint32_t count);
    ~FrameRing();
    uint32_t count() const { return uint32_t(cmds_.size()); }
    uint32_t slot(uint64_t frame) const { return uint32_t(frame % cmds_.size()); }
    // True when the slot held a submitted frame that has now finished (its results may be read).
    bool begin(uint64_t frame, VkCommandBuffer* cmd);
    void end(uint64_t frame);
    // Submitted at end(), signalled when the host observed the fence (in begin or drain).
    std::chrono::steady_clock::time_point fenceSeen(uint32_t slot) const { return fenceSeen_[slot]; }
    void waitSlot(uint32_t slot);  // waits a pending slot's fence (no reset); no-op if not pending
    VkFence fence(uint32_t slot) const { return fences_[slot]; }
    bool pending(uint32_t slot) const { return pending_[slot]; }

private:
    Engine& engine_;
    std::vector<VkCommandBuffer> cmds_;
    std::vector<VkFence> fences_;
    std::vector<bool> pending_;
    std::vector<std::chrono::steady_clock::time_point> fenceSeen_;
};

// The frames of a video, resized, looping at the end.
class VideoFrames {
public:
    VideoFrames(const std::string& path, cv::Size size);
    cv::Mat next();  // BGR8, of the given size

private:
    cv::VideoCapture capture_;
    cv::Size size_;
    std::string path_;
};

// The host's scene: a video frame uploaded into the colour image, a lit orange-red cube drawn over it
// (perspective, depth-tested, dynamic rendering with LOAD_OP_LOAD), moving and turning with the frame
// index. The depth buffer is copied back so the test knows the object's screen mask exactly.
class Scene {
public:
    Scene(Engine& engine, VkExtent2D extent, VkFormat colourFormat, uint32_t slots);
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    // Uploads bgr (CV_8UC3, the scene's extent) through the slot's staging buffer, draws the cube of
    // `frame`, and copies the depth to the slot's readback. Afterwards the colour image is in
    // COLOR_ATTACHMENT_OPTIMAL, last written at COLOR_ATTACHMENT_OUTPUT with COLOR_ATTACHMENT_WRITE.
    // Expects the colour image as recordColourReadback (or nothing yet) left it.
    void record(VkCommandBuffer cmd, uint32_t slot, const cv::Mat& bgr, uint64_t frame);
    // Copies the colour image (in COLOR_ATTACHMENT_OPTIMAL, last touched by transfers as Impasto's
    // contract says) to the slot's readback; it stays in TRANSFER_SRC_OPTIMAL (record() discards it).
    void recordColourReadback(VkCommandBuffer cmd, uint32_t slot);

    const Image& colour() const { return colour_; }
    VkExtent2D extent() const { return extent_; }
    // After the slot's fence: the composed frame as BGR8, and the object's mask (255 where the cube is).
    cv::Mat composedBgr(uint32_t slot) const;
    cv::Mat objectMask(uint32_t slot) const;

private:
    Engine& engine_;
    VkExtent2D extent_;
    Image colour_, depth_;
    Buffer vertices_, indices_;
    uint32_t indexCount_ = 0;
    std::vector<Buffer> staging_, colourReadback_, depthReadback_;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
};

// Records a copy of `image` (in TRANSFER_SRC_OPTIMAL, made available to transfers) into `buffer`,
// followed by a barrier that makes the copy visible to the host.
void recordImageToBuffer(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, VkImageAspectFlags aspect,
                         const Buffer& buffer);
// A 4-byte-per-pixel readback as BGR8: `rgbaOrder` says whether the bytes are R,G,B,A (else B,G,R,A).
cv::Mat readbackBgr(const Buffer& buffer, VkExtent2D extent, bool rgbaOrder);

}  // namespace impasto::testing::host
