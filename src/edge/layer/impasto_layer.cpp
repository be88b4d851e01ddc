// VK_LAYER_IMPASTO_paint: paints every frame an application presents, at vkQueuePresentKHR, with
// impasto::PostProcess (pipelined, or synchronous as the settings say). It raises the instance to Vulkan 1.3 and turns on
// synchronization2 and dynamic rendering at device creation (in the feature structs the application
// chains, or in its own), adds the transfer usages to swapchain images, and at present records the
// painting of each image, waits on the application's semaphores and presents after its own work.
// Whatever fails (settings, device, a swapchain's format) is one line on stderr and that part of the
// application's frames passes through unpainted; the application is never taken down.
#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <vulkan/vk_layer.h>
#include <vulkan/vulkan.h>

#include "base/error.hpp"
#include "edge/layer_config.hpp"
#include "impasto/post_process.hpp"

namespace {

constexpr uint32_t kFramesInFlight = 2;

void say(const std::string& what) { std::fprintf(stderr, "impasto layer: %s\n", what.c_str()); }

// The loader's dispatch key of a dispatchable handle: instances, devices and their children share it.
void* keyOf(const void* handle) { return *static_cast<void* const*>(handle); }

// The toggle key, read at present with XQueryKeymap as vkBasalt does (libX11 loaded only when a display
// is there; without one, on Wayland for instance, the painting stays as enableOnLaunch set it).
class ToggleKey {
public:
    explicit ToggleKey(const std::string& keysym) {
        x11_ = dlopen("libX11.so.6", RTLD_NOW | RTLD_LOCAL);
        if (!x11_) return;
        auto open = reinterpret_cast<void* (*)(const char*)>(dlsym(x11_, "XOpenDisplay"));
        auto toSym = reinterpret_cast<unsigned long (*)(const char*)>(dlsym(x11_, "XStringToKeysym"));
        auto toCode = reinterpret_cast<unsigned char (*)(void*, unsigned long)>(dlsym(x11_, "XKeysymToKeycode"));
        query_ = reinterpret_cast<int (*)(void*, char*)>(dlsym(x11_, "XQueryKeymap"));
        close_ = reinterpret_cast<int (*)(void*)>(dlsym(x11_, "XCloseDisplay"));
        if (!open || !toSym || !toCode || !query_ || !close_) return;
        display_ = open(nullptr);
        if (!display_) return;
        const unsigned long sym = toSym(keysym.c_str());
        code_ = sym ? toCode(display_, sym) : 0;
        if (!code_) say("toggleKey '" + keysym + "' is not a key of this display; the painting cannot be toggled");
    }
    ~ToggleKey() {
        if (display_) close_(display_);
        if (x11_) dlclose(x11_);
    }
    ToggleKey(const ToggleKey&) = delete;
    ToggleKey& operator=(const ToggleKey&) = delete;

    // True once per press.
    bool pressed() {
        if (!display_ || !code_) return false;
        char keys[32] = {};
        query_(display_, keys);
        const bool down = (keys[code_ / 8] >> (code_ % 8)) & 1;
        const bool press = down && !down_;
        down_ = down;
        return press;
    }

private:
    void* x11_ = nullptr;
    void* display_ = nullptr;
    int (*query_)(void*, char*) = nullptr;
    int (*close_)(void*) = nullptr;
    unsigned char code_ = 0;
    bool down_ = false;
};

struct InstanceData {
    VkInstance instance = VK_NULL_HANDLE;
    PFN_vkGetInstanceProcAddr next = nullptr;
    PFN_vkDestroyInstance destroy = nullptr;
    PFN_vkCreateDevice createDevice = nullptr;
    PFN_vkGetPhysicalDeviceProperties properties = nullptr;
    PFN_vkGetPhysicalDeviceQueueFamilyProperties families = nullptr;
    uint32_t apiVersion = 0;
};

struct SwapchainData {
    std::unique_ptr<impasto::PostProcess> post;
    std::vector<VkImage> images;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{};
    uint64_t frame = 0;
};

struct DeviceData {
    VkDevice device = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    InstanceData* instance = nullptr;
    PFN_vkGetDeviceProcAddr next = nullptr;
    PFN_vkSetDeviceLoaderData setLoaderData = nullptr;
    bool usable = false;  // Vulkan 1.3 with the features on: painting is possible
    uint32_t family = UINT32_MAX;  // a queue family with graphics and compute the application created
    std::vector<VkQueueFamilyProperties> families;
    VkPhysicalDeviceVulkan13Features enabled13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 enabled{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &enabled13};

#define IMPASTO_LAYER_DEVICE_FUNCTIONS(X)                                                                \
    X(DestroyDevice) X(GetDeviceQueue) X(CreateSwapchainKHR) X(DestroySwapchainKHR) X(GetSwapchainImagesKHR) \
    X(QueuePresentKHR) X(QueueSubmit) X(CreateCommandPool) X(DestroyCommandPool) X(AllocateCommandBuffers)   \
    X(BeginCommandBuffer) X(EndCommandBuffer) X(ResetCommandBuffer) X(CreateFence) X(DestroyFence)         \
    X(WaitForFences) X(ResetFences) X(CreateSemaphore) X(DestroySemaphore) X(DeviceWaitIdle)
#define IMPASTO_LAYER_MEMBER(name) PFN_vk##name name = nullptr;
    IMPASTO_LAYER_DEVICE_FUNCTIONS(IMPASTO_LAYER_MEMBER)
#undef IMPASTO_LAYER_MEMBER

    std::unordered_map<VkQueue, uint32_t> queueFamilies;
    std::unordered_map<VkSwapchainKHR, std::unique_ptr<SwapchainData>> swapchains;
    // The present-time submissions: a ring of command buffers, each with its fence and semaphore.
    VkCommandPool pool = VK_NULL_HANDLE;
    struct Slot {
        VkCommandBuffer cmd = VK_NULL_HANDLE;
        VkFence fence = VK_NULL_HANDLE;
        VkSemaphore done = VK_NULL_HANDLE;
    };
    std::vector<Slot> slots;
    uint64_t presents = 0;
    // Per painted present, in ms: the whole hook on the CPU (waiting for the slot included), and the
    // painting's own CPU stages inside recordFrame (tracking, warping, tracing, the quads).
    std::vector<double> hookMs, paintingMs;
};

struct Global {
    std::mutex mutex;
    std::unordered_map<void*, std::unique_ptr<InstanceData>> instances;
    std::unordered_map<void*, std::unique_ptr<DeviceData>> devices;
    bool settingsRead = false;
    bool settingsOk = false;
    impasto::LayerSettings settings;
    std::string configJson;
    std::unique_ptr<ToggleKey> toggle;
    bool enabled = true;
    bool stats = false;  // IMPASTO_LAYER_STATS=1: a line of the present hook's CPU times at device destruction
};

Global& global() {
    static Global* g = new Global();  // lives to the process's end: an application may present late
    return *g;
}

// Read once, when the first device appears; a bad file leaves the application unpainted.
void readSettings(Global& g) {
    if (g.settingsRead) return;
    g.settingsRead = true;
    const char* stats = std::getenv("IMPASTO_LAYER_STATS");
    g.stats = stats && std::strcmp(stats, "1") == 0;
    try {
        g.settings = impasto::loadLayerSettings(impasto::executableName());
        if (!g.settings.configFile.empty()) {
            std::ifstream in(g.settings.configFile);
            if (!in) throw impasto::Error("cannot read config '" + g.settings.configFile + "'");
            std::stringstream text;
            text << in.rdbuf();
            g.configJson = text.str();
        }
        g.settingsOk = true;
        g.enabled = g.settings.enableOnLaunch;
        g.toggle = std::make_unique<ToggleKey>(g.settings.toggleKey);
    } catch (const std::exception& e) {
        say(std::string(e.what()) + "; the application runs unpainted");
    }
}

template <class T>
const T* findInChain(const void* next, VkStructureType type) {
    for (auto* s = static_cast<const VkBaseInStructure*>(next); s; s = s->pNext)
        if (s->sType == type) return reinterpret_cast<const T*>(s);
    return nullptr;
}

VkLayerInstanceCreateInfo* instanceLink(const VkInstanceCreateInfo* info) {
    for (auto* s = static_cast<const VkBaseInStructure*>(info->pNext); s; s = s->pNext) {
        auto* l = reinterpret_cast<VkLayerInstanceCreateInfo*>(const_cast<VkBaseInStructure*>(s));
        if (s->sType == VK_STRUCTURE_TYPE_LOADER_INSTANCE_CREATE_INFO && l->function == VK_LAYER_LINK_INFO) return l;
    }
    return nullptr;
}

VkLayerDeviceCreateInfo* deviceInfo(const VkDeviceCreateInfo* info, VkLayerFunction function) {
    for (auto* s = static_cast<const VkBaseInStructure*>(info->pNext); s; s = s->pNext) {
        auto* l = reinterpret_cast<VkLayerDeviceCreateInfo*>(const_cast<VkBaseInStructure*>(s));
        if (s->sType == VK_STRUCTURE_TYPE_LOADER_DEVICE_CREATE_INFO && l->function == function) return l;
    }
    return nullptr;
}

VKAPI_ATTR VkResult VKAPI_CALL CreateInstance(const VkInstanceCreateInfo* info, const VkAllocationCallbacks* alloc,
                                              VkInstance* out) {
    VkLayerInstanceCreateInfo* link = instanceLink(info);
    if (!link || !link->u.pLayerInfo) return VK_ERROR_INITIALIZATION_FAILED;
    PFN_vkGetInstanceProcAddr next = link->u.pLayerInfo->pfnNextGetInstanceProcAddr;
    link->u.pLayerInfo = link->u.pLayerInfo->pNext;  // the next layer takes the rest of the chain
    auto create = reinterpret_cast<PFN_vkCreateInstance>(next(VK_NULL_HANDLE, "vkCreateInstance"));
    if (!create) return VK_ERROR_INITIALIZATION_FAILED;
    // Vulkan 1.3 for the painting (synchronization2, dynamic rendering in core). Every loader since 1.1
    // takes any version; a device below it is passed through unpainted (CreateDevice).
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    if (info->pApplicationInfo) app = *info->pApplicationInfo;
    if (app.apiVersion < VK_API_VERSION_1_3) app.apiVersion = VK_API_VERSION_1_3;
    VkInstanceCreateInfo mine = *info;
    mine.pApplicationInfo = &app;
    const VkResult r = create(&mine, alloc, out);
    if (r != VK_SUCCESS) return r;
    auto data = std::make_unique<InstanceData>();
    data->instance = *out;
    data->next = next;
    data->apiVersion = app.apiVersion;
    data->destroy = reinterpret_cast<PFN_vkDestroyInstance>(next(*out, "vkDestroyInstance"));
    data->createDevice = reinterpret_cast<PFN_vkCreateDevice>(next(*out, "vkCreateDevice"));
    data->properties = reinterpret_cast<PFN_vkGetPhysicalDeviceProperties>(next(*out, "vkGetPhysicalDeviceProperties"));
    data->families = reinterpret_cast<PFN_vkGetPhysicalDeviceQueueFamilyProperties>(
        next(*out, "vkGetPhysicalDeviceQueueFamilyProperties"));
    Global& g = global();
    std::lock_guard<std::mutex> lock(g.mutex);
    g.instances[keyOf(*out)] = std::move(data);
    return VK_SUCCESS;
}

VKAPI_ATTR void VKAPI_CALL DestroyInstance(VkInstance instance, const VkAllocationCallbacks* alloc) {
    Global& g = global();
    std::unique_ptr<InstanceData> data;
    {
        std::lock_guard<std::mutex> lock(g.mutex);
        auto it = g.instances.find(keyOf(instance));
        if (it == g.instances.end()) return;
        data = std::move(it->second);
        g.instances.erase(it);
    }
    data->destroy(instance, alloc);
}

VKAPI_ATTR VkResult VKAPI_CALL CreateDevice(VkPhysicalDevice physical, const VkDeviceCreateInfo* info,
                                            const VkAllocationCallbacks* alloc, VkDevice* out) {
    Global& g = global();
    InstanceData* instance = nullptr;
    {
        std::lock_guard<std::mutex> lock(g.mutex);
        auto it = g.instances.find(keyOf(physical));
        if (it != g.instances.end()) instance = it->second.get();
        readSettings(g);
    }
    VkLayerDeviceCreateInfo* link = deviceInfo(info, VK_LAYER_LINK_INFO);
    if (!instance || !link || !link->u.pLayerInfo) return VK_ERROR_INITIALIZATION_FAILED;
    PFN_vkGetDeviceProcAddr nextDevice = link->u.pLayerInfo->pfnNextGetDeviceProcAddr;
    link->u.pLayerInfo = link->u.pLayerInfo->pNext;
    VkLayerDeviceCreateInfo* loaderData = deviceInfo(info, VK_LOADER_DATA_CALLBACK);

    VkPhysicalDeviceProperties props;
    instance->properties(physical, &props);
    const bool core13 = std::min(props.apiVersion, instance->apiVersion) >= VK_API_VERSION_1_3;
    // synchronization2 and dynamic rendering: set in the application's own structs where it chains them
    // (Vulkan13Features or the single-feature ones), added as single-feature structs otherwise.
    VkDeviceCreateInfo mine = *info;
    VkPhysicalDeviceSynchronization2Features sync2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES};
    VkPhysicalDeviceDynamicRenderingFeatures dynamic{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES};
    if (core13 && g.settingsOk) {
        auto* v13 = const_cast<VkPhysicalDeviceVulkan13Features*>(
            findInChain<VkPhysicalDeviceVulkan13Features>(info->pNext, VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES));
        if (v13) {
            v13->synchronization2 = VK_TRUE;
            v13->dynamicRendering = VK_TRUE;
        } else {
            auto* s = const_cast<VkPhysicalDeviceSynchronization2Features*>(findInChain<VkPhysicalDeviceSynchronization2Features>(
                info->pNext, VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES));
            auto* d = const_cast<VkPhysicalDeviceDynamicRenderingFeatures*>(findInChain<VkPhysicalDeviceDynamicRenderingFeatures>(
                info->pNext, VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES));
            const void* chain = info->pNext;
            if (s) {
                s->synchronization2 = VK_TRUE;
            } else {
                sync2.synchronization2 = VK_TRUE;
                sync2.pNext = const_cast<void*>(chain);
                chain = &sync2;
            }
            if (d) {
                d->dynamicRendering = VK_TRUE;
            } else {
                dynamic.dynamicRendering = VK_TRUE;
                dynamic.pNext = const_cast<void*>(chain);
                chain = &dynamic;
            }
            mine.pNext = chain;
        }
    }
    auto create = reinterpret_cast<PFN_vkCreateDevice>(instance->next(instance->instance, "vkCreateDevice"));
    const VkResult r = create(physical, &mine, alloc, out);
    if (r != VK_SUCCESS) return r;

    auto data = std::make_unique<DeviceData>();
    data->device = *out;
    data->physical = physical;
    data->instance = instance;
    data->next = nextDevice;
    data->setLoaderData = loaderData ? loaderData->u.pfnSetDeviceLoaderData : nullptr;
#define IMPASTO_LAYER_LOAD(name) data->name = reinterpret_cast<PFN_vk##name>(nextDevice(*out, "vk" #name));
    IMPASTO_LAYER_DEVICE_FUNCTIONS(IMPASTO_LAYER_LOAD)
#undef IMPASTO_LAYER_LOAD
    uint32_t n = 0;
    instance->families(physical, &n, nullptr);
    data->families.resize(n);
    instance->families(physical, &n, data->families.data());
    const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    for (uint32_t i = 0; i < info->queueCreateInfoCount; ++i) {
        const uint32_t f = info->pQueueCreateInfos[i].queueFamilyIndex;
        if (f < n && (data->families[f].queueFlags & need) == need) {
            data->family = f;
            break;
        }
    }
    data->enabled13.synchronization2 = VK_TRUE;
    data->enabled13.dynamicRendering = VK_TRUE;
    data->usable = g.settingsOk && core13 && data->family != UINT32_MAX && data->QueuePresentKHR;
    if (g.settingsOk && !data->usable)
        say(std::string("device ") + props.deviceName +
            (core13 ? " has no queue with graphics and compute" : " is not Vulkan 1.3") + ": its frames pass unpainted");
    std::lock_guard<std::mutex> lock(g.mutex);
    g.devices[keyOf(*out)] = std::move(data);
    return VK_SUCCESS;
}

DeviceData* deviceOf(const void* handle) {
    Global& g = global();
    std::lock_guard<std::mutex> lock(g.mutex);
    auto it = g.devices.find(keyOf(handle));
    return it == g.devices.end() ? nullptr : it->second.get();
}

void destroySlots(DeviceData& d) {
    for (auto& s : d.slots) {
        if (s.fence) d.DestroyFence(d.device, s.fence, nullptr);
        if (s.done) d.DestroySemaphore(d.device, s.done, nullptr);
    }
    d.slots.clear();
    if (d.pool) d.DestroyCommandPool(d.device, d.pool, nullptr);
    d.pool = VK_NULL_HANDLE;
}

VKAPI_ATTR void VKAPI_CALL DestroyDevice(VkDevice device, const VkAllocationCallbacks* alloc) {
    Global& g = global();
    std::unique_ptr<DeviceData> data;
    {
        std::lock_guard<std::mutex> lock(g.mutex);
        auto it = g.devices.find(keyOf(device));
        if (it == g.devices.end()) return;
        data = std::move(it->second);
        g.devices.erase(it);
    }
    data->DeviceWaitIdle(device);
    data->swapchains.clear();
    destroySlots(*data);
    data->DestroyDevice(device, alloc);
    if (g.stats && !data->hookMs.empty()) {
        const auto median = [](std::vector<double> v) {
            std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
            return v[v.size() / 2];
        };
        std::fprintf(stderr,
                     "impasto layer: %zu frames painted; the present hook took %.2f ms of CPU a frame (median), "
                     "%.2f ms of it the painting's CPU stages\n",
                     data->hookMs.size(), median(data->hookMs), median(data->paintingMs));
    }
}

VKAPI_ATTR void VKAPI_CALL GetDeviceQueue(VkDevice device, uint32_t family, uint32_t index, VkQueue* queue) {
    DeviceData* d = deviceOf(device);
    d->GetDeviceQueue(device, family, index, queue);
    std::lock_guard<std::mutex> lock(global().mutex);
    d->queueFamilies[*queue] = family;
}

VKAPI_ATTR VkResult VKAPI_CALL CreateSwapchainKHR(VkDevice device, const VkSwapchainCreateInfoKHR* info,
                                                  const VkAllocationCallbacks* alloc, VkSwapchainKHR* out) {
    DeviceData* d = deviceOf(device);
    VkSwapchainCreateInfoKHR mine = *info;
    // Impasto blits the presented image in and its painting back: both transfer usages.
    if (d->usable) mine.imageUsage |= VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    const VkResult r = d->CreateSwapchainKHR(device, &mine, alloc, out);
    if (r != VK_SUCCESS || !d->usable) return r;
    auto sc = std::make_unique<SwapchainData>();
    sc->format = info->imageFormat;
    sc->extent = info->imageExtent;
    uint32_t n = 0;
    d->GetSwapchainImagesKHR(device, *out, &n, nullptr);
    sc->images.resize(n);
    d->GetSwapchainImagesKHR(device, *out, &n, sc->images.data());

    Global& g = global();
    VkQueue queue = VK_NULL_HANDLE;
    d->GetDeviceQueue(device, d->family, 0, &queue);
    impasto::PostProcessDesc desc{};
    desc.instance = d->instance->instance;
    desc.physicalDevice = d->physical;
    desc.device = device;
    desc.queueFamily = d->family;
    desc.queue = queue;
    desc.apiVersion = VK_API_VERSION_1_3;
    desc.enabledFeatures = &d->enabled;
    desc.getInstanceProcAddr = d->instance->next;
    desc.getDeviceProcAddr = d->next;
    desc.maxExtent = info->imageExtent;
    desc.framesInFlight = kFramesInFlight;
    desc.style = g.settings.style == impasto::Style::Impressionist ? impasto::PaintStyle::Impressionist
                                                                  : impasto::PaintStyle::Curly;
    desc.preset = g.settings.preset.c_str();
    desc.configJson = g.configJson.c_str();
    desc.seed = g.settings.seed;
    desc.latency = g.settings.latency;
    const impasto::Result created = impasto::PostProcess::create(desc, sc->post);
    if (!created) say(std::string(created.message) + ": this swapchain's frames pass unpainted");
    std::lock_guard<std::mutex> lock(g.mutex);
    d->swapchains[*out] = std::move(sc);
    return VK_SUCCESS;
}

VKAPI_ATTR void VKAPI_CALL DestroySwapchainKHR(VkDevice device, VkSwapchainKHR swapchain,
                                               const VkAllocationCallbacks* alloc) {
    DeviceData* d = deviceOf(device);
    if (d->swapchains.count(swapchain)) {
        d->DeviceWaitIdle(device);  // the painting's command buffers are done before its PostProcess goes
        std::lock_guard<std::mutex> lock(global().mutex);
        d->swapchains.erase(swapchain);
    }
    d->DestroySwapchainKHR(device, swapchain, alloc);
}

// The ring of present-time submissions, made on the first painted present.
bool makeSlots(DeviceData& d) {
    if (!d.slots.empty()) return true;
    VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool.queueFamilyIndex = d.family;
    if (d.CreateCommandPool(d.device, &pool, nullptr, &d.pool) != VK_SUCCESS) return false;
    d.slots.resize(kFramesInFlight);
    for (auto& s : d.slots) {
        VkCommandBufferAllocateInfo a{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        a.commandPool = d.pool;
        a.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        a.commandBufferCount = 1;
        VkFenceCreateInfo f{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        f.flags = VK_FENCE_CREATE_SIGNALED_BIT;
        VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        if (d.AllocateCommandBuffers(d.device, &a, &s.cmd) != VK_SUCCESS ||
            d.CreateFence(d.device, &f, nullptr, &s.fence) != VK_SUCCESS ||
            d.CreateSemaphore(d.device, &sem, nullptr, &s.done) != VK_SUCCESS) {
            destroySlots(d);
            return false;
        }
        // A command buffer made below the loader carries no dispatch pointer until it is given one.
        if (d.setLoaderData) d.setLoaderData(d.device, s.cmd);
    }
    return true;
}

VKAPI_ATTR VkResult VKAPI_CALL QueuePresentKHR(VkQueue queue, const VkPresentInfoKHR* present) {
    DeviceData* d = deviceOf(queue);
    Global& g = global();
    if (g.toggle && g.toggle->pressed()) {
        g.enabled = !g.enabled;
        say(g.enabled ? "painting on" : "painting off");
        // Painting again starts a new painting: the strokes of before no longer match the frames.
        if (g.enabled)
            for (auto& [handle, sc] : d->swapchains)
                if (sc->post) sc->post->reset();
    }
    uint32_t family = UINT32_MAX;
    {
        std::lock_guard<std::mutex> lock(g.mutex);
        auto it = d->queueFamilies.find(queue);
        if (it != d->queueFamilies.end()) family = it->second;
    }
    const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    const bool canPaint = g.enabled && d->usable && family < d->families.size() &&
                          (d->families[family].queueFlags & need) == need && family == d->family;
    if (!canPaint || !makeSlots(*d)) return d->QueuePresentKHR(queue, present);

    const auto start = std::chrono::steady_clock::now();
    const bool synchronous = g.settings.latency == impasto::Latency::Synchronous;
    double paintingMs = 0.0;
    DeviceData::Slot& slot = d->slots[d->presents % d->slots.size()];
    d->WaitForFences(d->device, 1, &slot.fence, VK_TRUE, UINT64_MAX);
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    // The images this present paints.
    std::vector<std::pair<SwapchainData*, impasto::ImageRef>> targets;
    for (uint32_t i = 0; i < present->swapchainCount; ++i) {
        auto it = d->swapchains.find(present->pSwapchains[i]);
        if (it == d->swapchains.end() || !it->second->post) continue;
        SwapchainData& sc = *it->second;
        const uint32_t index = present->pImageIndices[i];
        if (index >= sc.images.size()) continue;
        targets.push_back({&sc,
                           {sc.images[index], VK_NULL_HANDLE, sc.format, sc.extent, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                            VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_WRITE_BIT}});
    }
    const auto failed = [&](SwapchainData& sc, const impasto::Result& r) {
        say(std::string(r.message) + ": this swapchain's frames pass unpainted from here");
        sc.post.reset();
    };
    std::vector<VkPipelineStageFlags> stages(present->waitSemaphoreCount, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT);
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = present->waitSemaphoreCount;
    submit.pWaitSemaphores = present->pWaitSemaphores;
    submit.pWaitDstStageMask = stages.data();
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &slot.cmd;
    if (synchronous) {
        // The analysis of this very frame, waited for here, then its painting: shapes from the frame
        // presented, at the cost of a GPU round trip inside the present.
        d->ResetCommandBuffer(slot.cmd, 0);
        d->BeginCommandBuffer(slot.cmd, &begin);
        for (auto& [sc, image] : targets)
            if (const impasto::Result r = sc->post->recordAnalysis(slot.cmd, sc->frame, image); !r) failed(*sc, r);
        d->EndCommandBuffer(slot.cmd);
        d->ResetFences(d->device, 1, &slot.fence);
        VkResult s = d->QueueSubmit(queue, 1, &submit, slot.fence);
        if (s == VK_SUCCESS) s = d->WaitForFences(d->device, 1, &slot.fence, VK_TRUE, UINT64_MAX);
        if (s != VK_SUCCESS) {
            say("the painting's analysis failed (VkResult " + std::to_string(int(s)) + ")");
            return s;
        }
        submit.waitSemaphoreCount = 0;  // the application's semaphores are spent
    }
    d->ResetCommandBuffer(slot.cmd, 0);
    d->BeginCommandBuffer(slot.cmd, &begin);
    bool painted = false;
    for (auto& [sc, image] : targets) {
        if (!sc->post) continue;
        const impasto::Result r =
            synchronous ? sc->post->recordPaint(slot.cmd, sc->frame, image, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR)
                        : sc->post->recordFrame(slot.cmd, sc->frame, image, image, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
        if (!r) {
            failed(*sc, r);
            continue;
        }
        ++sc->frame;
        painted = true;
        paintingMs += sc->post->lastFrameStats().cpuMs;
    }
    d->EndCommandBuffer(slot.cmd);
    // The painting waits on what the application's present waited on, and the present on the painting.
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &slot.done;
    d->ResetFences(d->device, 1, &slot.fence);
    const VkResult s = d->QueueSubmit(queue, 1, &submit, slot.fence);
    ++d->presents;
    if (s != VK_SUCCESS) {
        say("submitting the painting failed (VkResult " + std::to_string(int(s)) + ")");
        return s;
    }
    if (painted) {
        d->hookMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        d->paintingMs.push_back(paintingMs);
    }
    VkPresentInfoKHR mine = *present;
    mine.waitSemaphoreCount = 1;
    mine.pWaitSemaphores = &slot.done;
    return d->QueuePresentKHR(queue, &mine);
}

PFN_vkVoidFunction deviceFunction(const char* name) {
#define IMPASTO_LAYER_HOOK(fn) \
    if (std::strcmp(name, "vk" #fn) == 0) return reinterpret_cast<PFN_vkVoidFunction>(fn);
    IMPASTO_LAYER_HOOK(DestroyDevice)
    IMPASTO_LAYER_HOOK(GetDeviceQueue)
    IMPASTO_LAYER_HOOK(CreateSwapchainKHR)
    IMPASTO_LAYER_HOOK(DestroySwapchainKHR)
    IMPASTO_LAYER_HOOK(QueuePresentKHR)
#undef IMPASTO_LAYER_HOOK
    return nullptr;
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL GetDeviceProcAddr(VkDevice device, const char* name);

// The layer's entry points, handed to the loader by the negotiation below (the library exports no
// vkGet*ProcAddr of its own, so nothing in it binds to the loader's by name).
VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL GetInstanceProcAddr(VkInstance instance, const char* name) {
    if (std::strcmp(name, "vkGetInstanceProcAddr") == 0) return reinterpret_cast<PFN_vkVoidFunction>(GetInstanceProcAddr);
    if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) return reinterpret_cast<PFN_vkVoidFunction>(GetDeviceProcAddr);
    if (std::strcmp(name, "vkCreateInstance") == 0) return reinterpret_cast<PFN_vkVoidFunction>(CreateInstance);
    if (std::strcmp(name, "vkDestroyInstance") == 0) return reinterpret_cast<PFN_vkVoidFunction>(DestroyInstance);
    if (std::strcmp(name, "vkCreateDevice") == 0) return reinterpret_cast<PFN_vkVoidFunction>(CreateDevice);
    if (PFN_vkVoidFunction f = deviceFunction(name)) return f;
    if (!instance) return nullptr;
    Global& g = global();
    PFN_vkGetInstanceProcAddr next = nullptr;
    {
        std::lock_guard<std::mutex> lock(g.mutex);
        auto it = g.instances.find(keyOf(instance));
        if (it != g.instances.end()) next = it->second->next;
    }
    return next ? next(instance, name) : nullptr;
}

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL GetDeviceProcAddr(VkDevice device, const char* name) {
    if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) return reinterpret_cast<PFN_vkVoidFunction>(GetDeviceProcAddr);
    if (PFN_vkVoidFunction f = deviceFunction(name)) return f;
    DeviceData* d = device ? deviceOf(device) : nullptr;
    return d ? d->next(device, name) : nullptr;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) VKAPI_ATTR VkResult VKAPI_CALL
vkNegotiateLoaderLayerInterfaceVersion(VkNegotiateLayerInterface* version) {
    if (!version || version->sType != LAYER_NEGOTIATE_INTERFACE_STRUCT) return VK_ERROR_INITIALIZATION_FAILED;
    if (version->loaderLayerInterfaceVersion > 2) version->loaderLayerInterfaceVersion = 2;
    version->pfnGetInstanceProcAddr = GetInstanceProcAddr;
    version->pfnGetDeviceProcAddr = GetDeviceProcAddr;
    version->pfnGetPhysicalDeviceProcAddr = nullptr;
    return VK_SUCCESS;
}
