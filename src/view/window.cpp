#include "view/window.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "gpu/barriers.hpp"

namespace impasto::view {
namespace {

std::string gGlfwError;  // GLFW's last complaint, for the one line that says why a window failed

void onGlfwError(int, const char* description) { gGlfwError = description ? description : "unknown"; }

void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS) throw Error(std::string(what) + " failed (VkResult " + std::to_string(int(r)) + ")");
}

void checkImgui(VkResult r) {
    if (r < 0) throw Error("Dear ImGui's Vulkan backend failed (VkResult " + std::to_string(int(r)) + ")");
}

}  // namespace

WindowSystem::WindowSystem() {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) throw Error("cannot open a window: " + (gGlfwError.empty() ? "GLFW did not start" : gGlfwError));
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        throw Error("cannot open a window: GLFW finds no Vulkan loader that can present to this display");
    }
}

WindowSystem::~WindowSystem() { glfwTerminate(); }

void WindowSystem::addPresentationNeeds(gpu::ContextOptions& options) const {
    uint32_t n = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&n);
    if (!names) throw Error("cannot open a window: " + gGlfwError);
    for (uint32_t i = 0; i < n; ++i) options.instanceExtensions.emplace_back(names[i]);
    options.deviceExtensions.emplace_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    options.queueFilter = [](VkInstance instance, VkPhysicalDevice device, uint32_t family) {
        return glfwGetPhysicalDevicePresentationSupport(instance, device, family) == GLFW_TRUE;
    };
}

Window::Window(const gpu::Context& ctx, const std::string& title, int width, int height, KeyHandler onKey)
    : ctx_(ctx), onKey_(std::move(onKey)) {
    try {
        glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
        window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
        if (!window_) throw Error("cannot open a window: " + gGlfwError);
        glfwSetWindowUserPointer(window_, this);
        // Installed before ImGui's, which chains to it.
        glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
            auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
            if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
            if (ImGui::GetCurrentContext() && ImGui::GetIO().WantTextInput) return;
            if (self->onKey_) self->onKey_(key, mods);
        });
        surface_ = SurfaceHandle(ctx.instance());
        check(glfwCreateWindowSurface(ctx.instance(), window_, nullptr, surface_.out()), "creating the window's surface");
        VkBool32 presentable = VK_FALSE;
        vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physicalDevice(), ctx.queueFamily(), surface_.get(), &presentable);
        if (!presentable)
            throw Error("the Vulkan device " + ctx.deviceName() + " has no queue that can present to this window");

        uint32_t n = 0;
        vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface_.get(), &n, nullptr);
        std::vector<VkSurfaceFormatKHR> formats(n);
        vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice(), surface_.get(), &n, formats.data());
        if (formats.empty()) throw Error("the window's surface offers no format");
        // UNORM, so the painting's bytes reach the screen as they are in the PNG.
        format_ = formats[0];
        for (const VkSurfaceFormatKHR& f : formats)
            if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
                f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
                format_ = f;
                break;
            }
        if (format_.format != VK_FORMAT_B8G8R8A8_UNORM && format_.format != VK_FORMAT_R8G8B8A8_UNORM)
            throw Error("the window's surface offers no 8-bit RGBA or BGRA format");

        VkAttachmentDescription attachment{};
        attachment.format = format_.format;
        attachment.samples = VK_SAMPLE_COUNT_1_BIT;
        attachment.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;  // the picture copied in before
        attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        attachment.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        attachment.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        attachment.initialLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        attachment.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
        VkAttachmentReference colour{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
        VkSubpassDescription subpass{};
        subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
        subpass.colorAttachmentCount = 1;
        subpass.pColorAttachments = &colour;
        VkSubpassDependency dependency{};
        dependency.srcSubpass = VK_SUBPASS_EXTERNAL;
        dependency.dstSubpass = 0;
        dependency.srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
        dependency.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        dependency.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        dependency.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
        VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
        rp.attachmentCount = 1;
        rp.pAttachments = &attachment;
        rp.subpassCount = 1;
        rp.pSubpasses = &subpass;
        rp.dependencyCount = 1;
        rp.pDependencies = &dependency;
        renderPass_ = gpu::RenderPassHandle(ctx);
        check(ctx.vk().CreateRenderPass(ctx.device(), &rp, nullptr, renderPass_.out()), "creating the window's render pass");

        VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pool.queueFamilyIndex = ctx.queueFamily();
        commandPool_ = gpu::CommandPoolHandle(ctx);
        check(ctx.vk().CreateCommandPool(ctx.device(), &pool, nullptr, commandPool_.out()), "creating the window's command pool");
        VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = commandPool_.get();
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = 1;
        check(vkAllocateCommandBuffers(ctx.device(), &alloc, &cmd_), "allocating the window's command buffer");
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        acquired_ = gpu::SemaphoreHandle(ctx);
        check(ctx.vk().CreateSemaphore(ctx.device(), &si, nullptr, acquired_.out()), "creating a semaphore");
        VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
        done_ = gpu::FenceHandle(ctx);
        check(ctx.vk().CreateFence(ctx.device(), &fi, nullptr, done_.out()), "creating a fence");

        VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
        VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        dp.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
        dp.maxSets = 16;
        dp.poolSizeCount = 1;
        dp.pPoolSizes = sizes;
        descriptorPool_ = gpu::DescriptorPoolHandle(ctx);
        check(ctx.vk().CreateDescriptorPool(ctx.device(), &dp, nullptr, descriptorPool_.out()), "creating the panel's descriptor pool");

        createSwapchain();

        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        imguiContext_ = true;
        ImGui::GetIO().IniFilename = nullptr;  // the panel's layout is the program's, not a file's
        ImGui::StyleColorsDark();
        imguiGlfw_ = ImGui_ImplGlfw_InitForVulkan(window_, true);
        ImGui_ImplVulkan_InitInfo info{};
        info.Instance = ctx.instance();
        info.PhysicalDevice = ctx.physicalDevice();
        info.Device = ctx.device();
        info.QueueFamily = ctx.queueFamily();
        info.Queue = ctx.queue();
        info.DescriptorPool = descriptorPool_.get();
        info.MinImageCount = minImages_;
        info.ImageCount = uint32_t(images_.size());
        info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
        info.CheckVkResultFn = checkImgui;
        imguiVulkan_ = ImGui_ImplVulkan_Init(&info, renderPass_.get());
        if (!imguiGlfw_ || !imguiVulkan_) throw Error("Dear ImGui's GLFW or Vulkan backend did not start");
        uploadFonts();
    } catch (...) {
        teardown();  // a constructor that throws runs no destructor, only the members' own
        throw;
    }
}

Window::~Window() { teardown(); }

void Window::teardown() {
    if (ctx_.device()) vkDeviceWaitIdle(ctx_.device());
    if (imguiVulkan_) ImGui_ImplVulkan_Shutdown();
    if (imguiGlfw_) ImGui_ImplGlfw_Shutdown();
    if (imguiContext_) ImGui::DestroyContext();
    imguiVulkan_ = imguiGlfw_ = imguiContext_ = false;
    framebuffers_.clear();
    views_.clear();
    swapchain_.reset();
    surface_.reset();  // before its window
    if (window_) glfwDestroyWindow(window_);
    window_ = nullptr;
}

void Window::createSwapchain() {
    VkSurfaceCapabilitiesKHR caps;
    check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx_.physicalDevice(), surface_.get(), &caps),
          "reading the window's surface");
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
        throw Error("the window's swapchain images cannot be copied to (no TRANSFER_DST usage)");
    extent_ = caps.currentExtent;
    if (extent_.width == UINT32_MAX) {
        int w = 0, h = 0;
        glfwGetFramebufferSize(window_, &w, &h);
        extent_.width = std::clamp(uint32_t(w), caps.minImageExtent.width, caps.maxImageExtent.width);
        extent_.height = std::clamp(uint32_t(h), caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    minImages_ = caps.minImageCount + 1;
    if (caps.maxImageCount > 0) minImages_ = std::min(minImages_, caps.maxImageCount);
    VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(caps.supportedCompositeAlpha & alpha))
        alpha = VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface_.get();
    info.minImageCount = minImages_;
    info.imageFormat = format_.format;
    info.imageColorSpace = format_.colorSpace;
    info.imageExtent = extent_;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = alpha;
    info.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // the one mode every driver has
    info.clipped = VK_TRUE;
    info.oldSwapchain = swapchain_.get();
    SwapchainHandle next(ctx_.device());
    check(vkCreateSwapchainKHR(ctx_.device(), &info, nullptr, next.out()), "creating the window's swapchain");
    framebuffers_.clear();
    views_.clear();
    swapchain_ = std::move(next);

    uint32_t n = 0;
    vkGetSwapchainImagesKHR(ctx_.device(), swapchain_.get(), &n, nullptr);
    images_.resize(n);
    vkGetSwapchainImagesKHR(ctx_.device(), swapchain_.get(), &n, images_.data());
    for (VkImage image : images_) {
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = image;
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = format_.format;
        vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        gpu::ImageViewHandle view(ctx_);
        check(ctx_.vk().CreateImageView(ctx_.device(), &vi, nullptr, view.out()), "creating a swapchain image view");
        VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fb.renderPass = renderPass_.get();
        fb.attachmentCount = 1;
        fb.pAttachments = view.address();
        fb.width = extent_.width;
        fb.height = extent_.height;
        fb.layers = 1;
        gpu::FramebufferHandle framebuffer(ctx_);
        check(ctx_.vk().CreateFramebuffer(ctx_.device(), &fb, nullptr, framebuffer.out()), "creating a framebuffer");
        views_.push_back(std::move(view));
        framebuffers_.push_back(std::move(framebuffer));
    }
    while (rendered_.size() < images_.size()) {
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        gpu::SemaphoreHandle s(ctx_);
        check(ctx_.vk().CreateSemaphore(ctx_.device(), &si, nullptr, s.out()), "creating a semaphore");
        rendered_.push_back(std::move(s));
    }
    if (imguiVulkan_) ImGui_ImplVulkan_SetMinImageCount(minImages_);
}

void Window::uploadFonts() {
    check(vkResetCommandBuffer(cmd_, 0), "resetting a command buffer");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd_, &begin), "beginning a command buffer");
    ImGui_ImplVulkan_CreateFontsTexture(cmd_);
    check(vkEndCommandBuffer(cmd_), "ending a command buffer");
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd_;
    check(vkQueueSubmit(ctx_.queue(), 1, &submit, VK_NULL_HANDLE), "uploading the panel's font");
    check(vkQueueWaitIdle(ctx_.queue()), "uploading the panel's font");
    ImGui_ImplVulkan_DestroyFontUploadObjects();
}

bool Window::shouldClose() const { return glfwWindowShouldClose(window_); }

void Window::close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }

cv::Size Window::size() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return {w, h};
}

void Window::beginUi() {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void Window::record(VkCommandBuffer cmd, uint32_t index, const cv::Mat& picture, ImDrawData* ui) {
    VkImage image = images_[index];
    // After the acquire's semaphore, which the submission waits for at the transfer stage.
    gpu::pipelineBarrier(ctx_, cmd, {},
                         {gpu::imageBarrier(image, VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                                            VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                            VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL)});
    VkClearColorValue background{{0.06f, 0.06f, 0.07f, 1.f}};
    VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdClearColorImage(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &background, 1, &range);
    const uint32_t w = std::min(uint32_t(picture.cols), extent_.width), h = std::min(uint32_t(picture.rows), extent_.height);
    if (w > 0 && h > 0) {
        // The copy writes over the clear.
        gpu::pipelineBarrier(ctx_, cmd,
                             {gpu::memoryBarrier(VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                 VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT)});
        VkBufferImageCopy copy{};
        copy.bufferRowLength = uint32_t(picture.cols);
        copy.bufferImageHeight = uint32_t(picture.rows);
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.imageExtent = {w, h, 1};
        vkCmdCopyBufferToImage(cmd, staging_.handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
    }
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = renderPass_.get();
    rp.framebuffer = framebuffers_[index].get();
    rp.renderArea.extent = extent_;
    vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ui, cmd);
    vkCmdEndRenderPass(cmd);
}

void Window::present(const cv::Mat& picture) {
    ImGui::Render();
    ImDrawData* ui = ImGui::GetDrawData();
    const cv::Size fb = size();
    if (fb.width == 0 || fb.height == 0) return;  // minimised: nothing to show
    if (uint32_t(fb.width) != extent_.width || uint32_t(fb.height) != extent_.height) {
        check(vkDeviceWaitIdle(ctx_.device()), "waiting for the device");
        createSwapchain();
    }
    check(vkWaitForFences(ctx_.device(), 1, done_.address(), VK_TRUE, UINT64_MAX), "waiting for the last frame");

    // The picture, in the swapchain's byte order, where the copy reads it.
    const VkDeviceSize bytes = VkDeviceSize(picture.total()) * 4;
    if (bytes > 0 && (!staging_ || staging_.size() < bytes))
        staging_ = gpu::Buffer(ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUse::Upload, "view picture");
    if (bytes > 0) {
        cv::Mat mapped(picture.size(), CV_8UC4, staging_.mapped());
        cv::cvtColor(picture, mapped, format_.format == VK_FORMAT_B8G8R8A8_UNORM ? cv::COLOR_RGB2BGRA : cv::COLOR_RGB2RGBA);
    }

    uint32_t index = 0;
    VkResult acquired = vkAcquireNextImageKHR(ctx_.device(), swapchain_.get(), UINT64_MAX, acquired_.get(), VK_NULL_HANDLE, &index);
    if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
        check(vkDeviceWaitIdle(ctx_.device()), "waiting for the device");
        createSwapchain();
        return;
    }
    if (acquired != VK_SUBOPTIMAL_KHR) check(acquired, "acquiring a swapchain image");
    check(vkResetFences(ctx_.device(), 1, done_.address()), "resetting a fence");
    check(vkResetCommandBuffer(cmd_, 0), "resetting a command buffer");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd_, &begin), "beginning a command buffer");
    record(cmd_, index, picture, ui);
    check(vkEndCommandBuffer(cmd_), "ending a command buffer");

    const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = acquired_.address();
    submit.pWaitDstStageMask = &waitStage;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd_;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = rendered_[index].address();
    check(vkQueueSubmit(ctx_.queue(), 1, &submit, done_.get()), "submitting the window's frame");

    VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    present.waitSemaphoreCount = 1;
    present.pWaitSemaphores = rendered_[index].address();
    present.swapchainCount = 1;
    present.pSwapchains = swapchain_.address();
    present.pImageIndices = &index;
    const VkResult presented = vkQueuePresentKHR(ctx_.queue(), &present);
    if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR) {
        check(vkDeviceWaitIdle(ctx_.device()), "waiting for the device");
        createSwapchain();
    } else {
        check(presented, "presenting the window's frame");
    }
    // The picture's buffer and the command buffer are written again next frame.
    check(vkWaitForFences(ctx_.device(), 1, done_.address(), VK_TRUE, UINT64_MAX), "waiting for the frame");
}

}  // namespace impasto::view
