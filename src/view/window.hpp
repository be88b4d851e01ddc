// The window of `impasto view`: GLFW (X11, or Wayland with GLFW's Wayland build), a Vulkan swapchain
// on the painter's own device, and Dear ImGui's GLFW and Vulkan backends drawing the panel over the
// picture.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <vulkan/vulkan.h>

#include "gpu/context.hpp"
#include "gpu/handle.hpp"
#include "gpu/resources.hpp"
#include "view/view_handles.hpp"

struct GLFWwindow;
struct ImDrawData;

namespace impasto::view {

// GLFW itself, for the process: throws Error "cannot open a window: ..." (GLFW's reason) when there
// is no display or no Vulkan loader it can use.
class WindowSystem {
public:
    WindowSystem();
    ~WindowSystem();
    WindowSystem(const WindowSystem&) = delete;
    WindowSystem& operator=(const WindowSystem&) = delete;

    // What the painter's context needs so that its device can present to a window of this system.
    void addPresentationNeeds(gpu::ContextOptions& options) const;
};

class Window {
public:
    using KeyHandler = std::function<void(int key, int mods)>;

    // A window of width x height pixels; `onKey` sees each key press the panel's text fields do not take.
    Window(const gpu::Context& ctx, const std::string& title, int width, int height, KeyHandler onKey);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    bool shouldClose() const;
    void close();
    // Starts an ImGui frame (input, window size): call before any ImGui widget of the frame.
    void beginUi();
    // Shows `picture` (CV_8UC3 RGB) at the window's top-left corner, pixel for pixel, on a dark
    // background, and the ImGui frame begun by beginUi() over it; waits for the frame's GPU work.
    void present(const cv::Mat& picture);
    cv::Size size() const;  // the window's framebuffer, in pixels

private:
    void teardown();  // what the members' own destructors do not: ImGui, the order surface then window
    void createSwapchain();
    void uploadFonts();
    void record(VkCommandBuffer cmd, uint32_t image, const cv::Mat& picture, ImDrawData* ui);

    const gpu::Context& ctx_;
    GLFWwindow* window_ = nullptr;
    KeyHandler onKey_;
    SurfaceHandle surface_;
    VkSurfaceFormatKHR format_{};
    VkExtent2D extent_{};
    uint32_t minImages_ = 2;
    SwapchainHandle swapchain_;
    std::vector<VkImage> images_;
    std::vector<gpu::ImageViewHandle> views_;
    std::vector<gpu::FramebufferHandle> framebuffers_;
    std::vector<gpu::SemaphoreHandle> rendered_;  // one per swapchain image: what its present waits for
    gpu::RenderPassHandle renderPass_;
    gpu::DescriptorPoolHandle descriptorPool_;
    gpu::CommandPoolHandle commandPool_;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    gpu::SemaphoreHandle acquired_;
    gpu::FenceHandle done_;
    gpu::Buffer staging_;  // the picture in the swapchain's byte order
    bool imguiVulkan_ = false, imguiGlfw_ = false, imguiContext_ = false;
};

}  // namespace impasto::view
