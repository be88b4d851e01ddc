#include "support/host_engine.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#define GLM_FORCE_DEPTH_ZERO_TO_ONE
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <opencv2/imgproc.hpp>

#include "host_object_frag.h"
#include "host_object_vert.h"

namespace impasto::testing::host {
namespace {

std::atomic<uint64_t> gMessages{0};

VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                         VkDebugUtilsMessageTypeFlagsEXT type,
                                         const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
    // The messenger is created for warnings and errors only. What the validation layer says counts, of
    // every type; the loader's notices (ID "Loader Message": that VK_INSTANCE_LAYERS added a layer, the
    // way a host's users enable validation) are no validation message.
    const bool loader = data && data->pMessageIdName && std::strcmp(data->pMessageIdName, "Loader Message") == 0;
    if (!loader &&
        (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT))) {
        ++gMessages;
        const char* kind = (type & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT)    ? "validation"
                           : (type & VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT) ? "performance"
                                                                                      : "general";
        std::fprintf(stderr, "host engine: vulkan %s %s: %s\n", kind,
                     (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning",
                     data && data->pMessage ? data->pMessage : "(no message)");
    }
    return VK_FALSE;
}

void check(VkResult r, const char* what) {
    if (r != VK_SUCCESS) throw std::runtime_error(std::string("host engine: ") + what + " failed: VkResult " + std::to_string(int(r)));
}

bool hasLayer(const char* name) {
    uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    return std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

VkImageMemoryBarrier2 imageBarrier(VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                                   VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, 1, 0, 1};
    return b;
}

VkBufferMemoryBarrier2 bufferBarrier(VkBuffer buffer, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                                     VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkBufferMemoryBarrier2 b{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.buffer = buffer;
    b.offset = 0;
    b.size = VK_WHOLE_SIZE;
    return b;
}

void barriers(VkCommandBuffer cmd, const std::vector<VkImageMemoryBarrier2>& images,
              const std::vector<VkBufferMemoryBarrier2>& buffers = {}) {
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = uint32_t(images.size());
    dep.pImageMemoryBarriers = images.data();
    dep.bufferMemoryBarrierCount = uint32_t(buffers.size());
    dep.pBufferMemoryBarriers = buffers.data();
    vkCmdPipelineBarrier2(cmd, &dep);
}

VkShaderModule shaderModule(VkDevice device, const uint32_t* code, size_t bytes) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = bytes;
    info.pCode = code;
    VkShaderModule m = VK_NULL_HANDLE;
    check(vkCreateShaderModule(device, &info, nullptr, &m), "vkCreateShaderModule");
    return m;
}

constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

struct Push {
    glm::mat4 mvp;
    glm::mat4 model;
};

// The cube's pose at a frame: it drifts sideways (about 8 px per frame at 320x240) and turns a little.
Push cubePose(uint64_t frame, VkExtent2D extent) {
    const float t = float(frame);
    glm::mat4 model = glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f + 0.6f * std::sin(0.2f * t), 0.2f, -4.2f));
    model = glm::rotate(model, 0.55f, glm::vec3(1.0f, 0.0f, 0.0f));                 // tilted: the top face shows
    model = glm::rotate(model, 0.75f + 0.2f * t, glm::vec3(0.0f, 1.0f, 0.0f));       // turning about its axis
    glm::mat4 proj = glm::perspective(glm::radians(45.0f), float(extent.width) / float(extent.height), 0.1f, 20.0f);
    proj[1][1] *= -1.0f;  // Vulkan's clip space has +Y down
    return {proj * model, model};
}

}  // namespace

uint64_t validationMessageCount() { return gMessages.load(); }

// ---------------------------------------------------------------------------------------------------
Engine::Engine(bool validation) {
    const char* kValidation = "VK_LAYER_KHRONOS_validation";
    if (validation && !hasLayer(kValidation))
        throw std::runtime_error("host engine: VK_LAYER_KHRONOS_validation is missing (apt-get install vulkan-validationlayers)");

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "impasto host engine test";
    app.pEngineName = "host engine";
    app.apiVersion = VK_API_VERSION_1_3;

    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = onMessage;

    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.pNext = &messengerInfo;  // the messenger also sees instance creation and destruction
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;

    std::vector<const char*> layers;
    if (validation) layers.push_back(kValidation);
    const char* extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pNext = validation ? static_cast<const void*>(&features) : static_cast<const void*>(&messengerInfo);
    info.pApplicationInfo = &app;
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = 1;
    info.ppEnabledExtensionNames = extensions;
    check(vkCreateInstance(&info, nullptr, &instance_), "vkCreateInstance");
    auto createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!createMessenger) throw std::runtime_error("host engine: no vkCreateDebugUtilsMessengerEXT");
    check(createMessenger(instance_, &messengerInfo, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");

    // lavapipe if present, else the first Vulkan 1.3 device with a graphics + compute queue.
    uint32_t n = 0;
    check(vkEnumeratePhysicalDevices(instance_, &n, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> devices(n);
    check(vkEnumeratePhysicalDevices(instance_, &n, devices.data()), "vkEnumeratePhysicalDevices");
    auto familyOf = [](VkPhysicalDevice pd) -> int {
        uint32_t count = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(pd, &count, nullptr);
        std::vector<VkQueueFamilyProperties> families(count);
        vkGetPhysicalDeviceQueueFamilyProperties(pd, &count, families.data());
        for (uint32_t i = 0; i < count; ++i)
            if ((families[i].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) ==
                (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT))
                return int(i);
        return -1;
    };
    int chosen = -1;
    for (int pass = 0; pass < 2 && chosen < 0; ++pass)
        for (uint32_t i = 0; i < n && chosen < 0; ++i) {
            VkPhysicalDeviceProperties p;
            vkGetPhysicalDeviceProperties(devices[i], &p);
            if (p.apiVersion < VK_API_VERSION_1_3 || familyOf(devices[i]) < 0) continue;
            if (pass == 0 && std::string(p.deviceName).find("llvmpipe") == std::string::npos) continue;
            chosen = int(i);
        }
    if (chosen < 0) throw std::runtime_error("host engine: no Vulkan 1.3 device with a graphics + compute queue");
    physical_ = devices[size_t(chosen)];
    queueFamily_ = uint32_t(familyOf(physical_));
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(physical_, &props);
    deviceName_ = props.deviceName;
    apiVersion_ = VK_API_VERSION_1_3;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

    VkPhysicalDeviceFeatures supported{};
    vkGetPhysicalDeviceFeatures(physical_, &supported);
    features13_ = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    features13_.synchronization2 = VK_TRUE;
    features13_.dynamicRendering = VK_TRUE;
    features2_ = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &features13_};
    features2_.features.pipelineStatisticsQuery = supported.pipelineStatisticsQuery;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queueInfo.queueFamilyIndex = queueFamily_;
    queueInfo.queueCount = 1;
    queueInfo.pQueuePriorities = &priority;
    VkDeviceCreateInfo dinfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features2_};
    dinfo.queueCreateInfoCount = 1;
    dinfo.pQueueCreateInfos = &queueInfo;
    check(vkCreateDevice(physical_, &dinfo, nullptr, &device_), "vkCreateDevice");
    vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);

    VkCommandPoolCreateInfo pinfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pinfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pinfo.queueFamilyIndex = queueFamily_;
    check(vkCreateCommandPool(device_, &pinfo, nullptr, &pool_), "vkCreateCommandPool");
}

Engine::~Engine() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

uint32_t Engine::memoryType(uint32_t bits, VkMemoryPropertyFlags wanted) const {
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    throw std::runtime_error("host engine: no memory type with the wanted properties");
}

Buffer Engine::createBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible) {
    Buffer b;
    b.size = size;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    check(vkCreateBuffer(device_, &info, nullptr, &b.buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, b.buffer, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = memoryType(req.memoryTypeBits, hostVisible ? (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                                                                       : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    check(vkAllocateMemory(device_, &alloc, nullptr, &b.memory), "vkAllocateMemory");
    check(vkBindBufferMemory(device_, b.buffer, b.memory, 0), "vkBindBufferMemory");
    if (hostVisible) check(vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped), "vkMapMemory");
    return b;
}

Image Engine::createImage(VkExtent2D extent, VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect) {
    Image img;
    img.format = format;
    img.extent = extent;
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {extent.width, extent.height, 1};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    check(vkCreateImage(device_, &info, nullptr, &img.image), "vkCreateImage");
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device_, img.image, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    check(vkAllocateMemory(device_, &alloc, nullptr, &img.memory), "vkAllocateMemory");
    check(vkBindImageMemory(device_, img.image, img.memory, 0), "vkBindImageMemory");
    // A view only where the usage allows one (an image used only by transfers has none).
    const VkImageUsageFlags viewable = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                       VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT;
    if (!(usage & viewable)) return img;
    VkImageViewCreateInfo vinfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vinfo.image = img.image;
    vinfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vinfo.format = format;
    vinfo.subresourceRange = {aspect, 0, 1, 0, 1};
    check(vkCreateImageView(device_, &vinfo, nullptr, &img.view), "vkCreateImageView");
    return img;
}

void Engine::destroy(Buffer& b) {
    if (b.buffer) vkDestroyBuffer(device_, b.buffer, nullptr);
    if (b.memory) vkFreeMemory(device_, b.memory, nullptr);
    b = {};
}

void Engine::destroy(Image& i) {
    if (i.view) vkDestroyImageView(device_, i.view, nullptr);
    if (i.image) vkDestroyImage(device_, i.image, nullptr);
    if (i.memory) vkFreeMemory(device_, i.memory, nullptr);
    i = {};
}

VkCommandBuffer Engine::allocateCommandBuffer() {
    VkCommandBufferAllocateInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    info.commandPool = pool_;
    info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    info.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    check(vkAllocateCommandBuffers(device_, &info, &cmd), "vkAllocateCommandBuffers");
    return cmd;
}

void Engine::submit(VkCommandBuffer cmd, VkFence fence) {
    VkCommandBufferSubmitInfo cinfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cinfo.commandBuffer = cmd;
    VkSubmitInfo2 info{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    info.commandBufferInfoCount = 1;
    info.pCommandBufferInfos = &cinfo;
    check(vkQueueSubmit2(queue_, 1, &info, fence), "vkQueueSubmit2");
}

void Engine::submitAndWait(VkCommandBuffer cmd) {
    VkFenceCreateInfo finfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence = VK_NULL_HANDLE;
    check(vkCreateFence(device_, &finfo, nullptr, &fence), "vkCreateFence");
    try {
        submit(cmd, fence);
        check(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    } catch (...) {
        vkDestroyFence(device_, fence, nullptr);
        throw;
    }
    vkDestroyFence(device_, fence, nullptr);
}

// ---------------------------------------------------------------------------------------------------
FrameRing::FrameRing(Engine& engine, uint32_t count) : engine_(engine) {
    for (uint32_t i = 0; i < count; ++i) {
        cmds_.push_back(engine.allocateCommandBuffer());
        VkFenceCreateInfo info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        VkFence f = VK_NULL_HANDLE;
        check(vkCreateFence(engine.device(), &info, nullptr, &f), "vkCreateFence");
        fences_.push_back(f);
    }
    pending_.assign(count, false);
    fenceSeen_.resize(count);
}

FrameRing::~FrameRing() {
    for (uint32_t i = 0; i < count(); ++i) waitSlot(i);
    for (VkFence f : fences_) vkDestroyFence(engine_.device(), f, nullptr);
    vkFreeCommandBuffers(engine_.device(), engine_.commandPool(), count(), cmds_.data());
}

void FrameRing::waitSlot(uint32_t s) {
    if (!pending_[s]) return;
    check(vkWaitForFences(engine_.device(), 1, &fences_[s], VK_TRUE, UINT64_MAX), "vkWaitForFences");
    fenceSeen_[s] = std::chrono::steady_clock::now();
    pending_[s] = false;
}

bool FrameRing::begin(uint64_t frame, VkCommandBuffer* cmd) {
    const uint32_t s = slot(frame);
    const bool finished = pending_[s];
    waitSlot(s);
    check(vkResetFences(engine_.device(), 1, &fences_[s]), "vkResetFences");
    check(vkResetCommandBuffer(cmds_[s], 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmds_[s], &info), "vkBeginCommandBuffer");
    *cmd = cmds_[s];
    return finished;
}

void FrameRing::end(uint64_t frame) {
    const uint32_t s = slot(frame);
    check(vkEndCommandBuffer(cmds_[s]), "vkEndCommandBuffer");
    engine_.submit(cmds_[s], fences_[s]);
    pending_[s] = true;
}

// ---------------------------------------------------------------------------------------------------
VideoFrames::VideoFrames(const std::string& path, cv::Size size) : size_(size), path_(path) {
    if (!capture_.open(path)) throw std::runtime_error("host engine: cannot open " + path + " (package opencv-doc)");
}

cv::Mat VideoFrames::next() {
    cv::Mat f;
    if (!capture_.read(f) || f.empty()) {
        capture_.release();
        if (!capture_.open(path_) || !capture_.read(f) || f.empty()) throw std::runtime_error("host engine: cannot read " + path_);
    }
    if (f.size() != size_) {
        cv::Mat r;
        cv::resize(f, r, size_, 0, 0, f.cols > size_.width ? cv::INTER_AREA : cv::INTER_LINEAR);
        f = r;
    }
    if (f.type() != CV_8UC3) throw std::runtime_error("host engine: " + path_ + " is not BGR8");
    return f;
}

// ---------------------------------------------------------------------------------------------------
Scene::Scene(Engine& engine, VkExtent2D extent, VkFormat colourFormat, uint32_t slots) : engine_(engine), extent_(extent) {
    colour_ = engine.createImage(extent, colourFormat,
                                 VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                 VK_IMAGE_ASPECT_COLOR_BIT);
    depth_ = engine.createImage(extent, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                VK_IMAGE_ASPECT_DEPTH_BIT);
    const VkDeviceSize pixels = VkDeviceSize(extent.width) * extent.height;
    for (uint32_t i = 0; i < slots; ++i) {
        staging_.push_back(engine.createBuffer(pixels * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true));
        colourReadback_.push_back(engine.createBuffer(pixels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true));
        depthReadback_.push_back(engine.createBuffer(pixels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true));
    }

    // A cube (half-size 0.45), flat normals, 4 vertices per face.
    struct Vertex { float p[3], n[3]; };
    std::vector<Vertex> verts;
    std::vector<uint16_t> idx;
    const float s = 0.45f;
    for (int axis = 0; axis < 3; ++axis)
        for (int sign = -1; sign <= 1; sign += 2) {
            float n[3] = {0, 0, 0};
            n[axis] = float(sign);
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const uint16_t base = uint16_t(verts.size());
            const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
            for (auto& c : corners) {
                Vertex vx{};
                vx.p[axis] = sign * s;
                vx.p[u] = c[0] * s;
                vx.p[v] = c[1] * s;
                std::memcpy(vx.n, n, sizeof n);
                verts.push_back(vx);
            }
            // Counter-clockwise seen from outside (u x v = axis); culling is off anyway.
            const uint16_t quad[6] = {0, 1, 2, 0, 2, 3};
            for (uint16_t q : quad) idx.push_back(uint16_t(base + q));
        }
    indexCount_ = uint32_t(idx.size());
    vertices_ = engine.createBuffer(verts.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
    std::memcpy(vertices_.mapped, verts.data(), verts.size() * sizeof(Vertex));
    indices_ = engine.createBuffer(idx.size() * sizeof(uint16_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, true);
    std::memcpy(indices_.mapped, idx.data(), idx.size() * sizeof(uint16_t));

    VkDevice dev = engine.device();
    VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(Push)};
    VkPipelineLayoutCreateInfo linfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    linfo.pushConstantRangeCount = 1;
    linfo.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(dev, &linfo, nullptr, &layout_), "vkCreatePipelineLayout");

    VkShaderModule vert = shaderModule(dev, spv_host_object_vert, sizeof spv_host_object_vert);
    VkShaderModule frag = shaderModule(dev, spv_host_object_frag, sizeof spv_host_object_frag);
    VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                                 {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vert;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = frag;
    stages[1].pName = "main";

    VkVertexInputBindingDescription binding{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attrs[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                  {1, 0, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(Vertex, n))}};
    VkPipelineVertexInputStateCreateInfo vin{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vin.vertexBindingDescriptionCount = 1;
    vin.pVertexBindingDescriptions = &binding;
    vin.vertexAttributeDescriptionCount = 2;
    vin.pVertexAttributeDescriptions = attrs;
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blendAttachment{};
    blendAttachment.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &blendAttachment;
    VkDynamicState dynamics[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dyn{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dyn.dynamicStateCount = 2;
    dyn.pDynamicStates = dynamics;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachmentFormats = &colour_.format;
    rendering.depthAttachmentFormat = kDepthFormat;

    VkGraphicsPipelineCreateInfo pinfo{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
    pinfo.stageCount = 2;
    pinfo.pStages = stages;
    pinfo.pVertexInputState = &vin;
    pinfo.pInputAssemblyState = &ia;
    pinfo.pViewportState = &vp;
    pinfo.pRasterizationState = &rs;
    pinfo.pMultisampleState = &ms;
    pinfo.pDepthStencilState = &ds;
    pinfo.pColorBlendState = &cb;
    pinfo.pDynamicState = &dyn;
    pinfo.layout = layout_;
    VkResult r = vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &pinfo, nullptr, &pipeline_);
    vkDestroyShaderModule(dev, vert, nullptr);
    vkDestroyShaderModule(dev, frag, nullptr);
    check(r, "vkCreateGraphicsPipelines");
}

Scene::~Scene() {
    VkDevice dev = engine_.device();
    vkDeviceWaitIdle(dev);
    if (pipeline_) vkDestroyPipeline(dev, pipeline_, nullptr);
    if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
    for (auto* list : {&staging_, &colourReadback_, &depthReadback_})
        for (Buffer& b : *list) engine_.destroy(b);
    engine_.destroy(vertices_);
    engine_.destroy(indices_);
    engine_.destroy(colour_);
    engine_.destroy(depth_);
}

void Scene::record(VkCommandBuffer cmd, uint32_t slot, const cv::Mat& bgr, uint64_t frame) {
    if (bgr.type() != CV_8UC3 || bgr.cols != int(extent_.width) || bgr.rows != int(extent_.height))
        throw std::runtime_error("host engine: the video frame does not match the scene");
    // The video frame, in the colour image's byte order.
    const bool bgraImage = colour_.format == VK_FORMAT_B8G8R8A8_UNORM || colour_.format == VK_FORMAT_B8G8R8A8_SRGB;
    cv::Mat staged(bgr.rows, bgr.cols, CV_8UC4, staging_[slot].mapped);
    cv::cvtColor(bgr, staged, bgraImage ? cv::COLOR_BGR2BGRA : cv::COLOR_BGR2RGBA);

    // The colour image was last read by transfers (Impasto's blit, our readback copy): discard it.
    // The depth image was last read by our readback copy. The slot's depth readback was last written
    // by the copy of frame n - slots, which the host has waited for.
    barriers(cmd,
             {imageBarrier(colour_.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                           VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT),
              imageBarrier(depth_.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                           VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                           VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                           VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT)});
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyBufferToImage(cmd, staging_[slot].buffer, colour_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    barriers(cmd, {imageBarrier(colour_.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT)});

    VkRenderingAttachmentInfo colourAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colourAttachment.imageView = colour_.view;
    colourAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colourAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    colourAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depthAttachment.imageView = depth_.view;
    depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depthAttachment.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, extent_};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &colourAttachment;
    rendering.pDepthAttachment = &depthAttachment;
    vkCmdBeginRendering(cmd, &rendering);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    VkViewport viewport{0, 0, float(extent_.width), float(extent_.height), 0.0f, 1.0f};
    VkRect2D scissor{{0, 0}, extent_};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices_.buffer, &offset);
    vkCmdBindIndexBuffer(cmd, indices_.buffer, 0, VK_INDEX_TYPE_UINT16);
    const Push push = cubePose(frame, extent_);
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof push, &push);
    vkCmdDrawIndexed(cmd, indexCount_, 1, 0, 0, 0);
    vkCmdEndRendering(cmd);

    barriers(cmd, {imageBarrier(depth_.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                                VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                                VK_ACCESS_2_TRANSFER_READ_BIT)});
    recordImageToBuffer(cmd, depth_.image, extent_, VK_IMAGE_ASPECT_DEPTH_BIT, depthReadback_[slot]);
}

void Scene::recordColourReadback(VkCommandBuffer cmd, uint32_t slot) {
    // Impasto left the image in COLOR_ATTACHMENT_OPTIMAL, last touched by its transfers.
    barriers(cmd, {imageBarrier(colour_.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, 0,
                                VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT)});
    recordImageToBuffer(cmd, colour_.image, extent_, VK_IMAGE_ASPECT_COLOR_BIT, colourReadback_[slot]);
}

cv::Mat Scene::composedBgr(uint32_t slot) const {
    const bool bgraImage = colour_.format == VK_FORMAT_B8G8R8A8_UNORM || colour_.format == VK_FORMAT_B8G8R8A8_SRGB;
    return readbackBgr(colourReadback_[slot], extent_, !bgraImage);
}

cv::Mat Scene::objectMask(uint32_t slot) const {
    cv::Mat depth(int(extent_.height), int(extent_.width), CV_32F, depthReadback_[slot].mapped);
    cv::Mat mask = depth < 1.0f;  // 255 where the cube was drawn
    return mask;
}

// ---------------------------------------------------------------------------------------------------
void recordImageToBuffer(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, VkImageAspectFlags aspect, const Buffer& buffer) {
    VkBufferImageCopy region{};
    region.imageSubresource = {aspect, 0, 0, 1};
    region.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer.buffer, 1, &region);
    barriers(cmd, {}, {bufferBarrier(buffer.buffer, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                     VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT)});
}

cv::Mat readbackBgr(const Buffer& buffer, VkExtent2D extent, bool rgbaOrder) {
    cv::Mat px(int(extent.height), int(extent.width), CV_8UC4, buffer.mapped);
    cv::Mat bgr;
    cv::cvtColor(px, bgr, rgbaOrder ? cv::COLOR_RGBA2BGR : cv::COLOR_BGRA2BGR);
    return bgr;
}

}  // namespace impasto::testing::host
