#include "gpu/context.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include "gpu/check.hpp"

// The loader's one export the library calls, for its own instance; everything else comes through it.
extern "C" VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL vkGetInstanceProcAddr(VkInstance instance, const char* pName);

namespace impasto::gpu {
namespace {

std::atomic<uint64_t> gValidationMessages{0};

VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT type,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
    // The validation layer's messages count; the loader's notices (ID "Loader Message", e.g. that
    // VK_INSTANCE_LAYERS added a layer) do not, whatever their severity.
    const bool loader = data && data->pMessageIdName && std::strcmp(data->pMessageIdName, "Loader Message") == 0;
    bool counts = !loader && ((severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ||
                              ((severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) &&
                               (type & (VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                        VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT))));
    if (counts) {
        ++gValidationMessages;
        std::fprintf(stderr, "impasto: vulkan validation: %s\n", data->pMessage);
    }
    return VK_FALSE;
}

bool hasLayer(const Dispatch& vk, const char* name) {
    uint32_t n = 0;
    vk.EnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vk.EnumerateInstanceLayerProperties(&n, layers.data());
    return std::any_of(layers.begin(), layers.end(),
                       [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool hasInstanceExtension(const Dispatch& vk, const char* name) {
    uint32_t n = 0;
    vk.EnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
    std::vector<VkExtensionProperties> exts(n);
    vk.EnumerateInstanceExtensionProperties(nullptr, &n, exts.data());
    return std::any_of(exts.begin(), exts.end(),
                       [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::vector<std::string> deviceExtensions(const Dispatch& vk, VkPhysicalDevice pd) {
    uint32_t n = 0;
    vk.EnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
    std::vector<VkExtensionProperties> exts(n);
    vk.EnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data());
    std::vector<std::string> names;
    for (auto& e : exts) names.emplace_back(e.extensionName);
    return names;
}

bool contains(const std::vector<std::string>& v, const char* s) {
    return std::find(v.begin(), v.end(), s) != v.end();
}

// A device Impasto can use: Vulkan 1.2+, one queue with graphics + compute, synchronization2 and
// dynamic rendering (core in 1.3, extensions on 1.2).
// With options, also the extensions and the queue test they ask for.
bool usable(const Dispatch& vk, VkPhysicalDevice pd, uint32_t* family, VkInstance instance = VK_NULL_HANDLE,
            const ContextOptions* options = nullptr) {
    VkPhysicalDeviceProperties p;
    vk.GetPhysicalDeviceProperties(pd, &p);
    if (p.apiVersion < VK_API_VERSION_1_2) return false;
    const auto exts = deviceExtensions(vk, pd);
    if (p.apiVersion < VK_API_VERSION_1_3) {
        if (!contains(exts, VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME) ||
            !contains(exts, VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME))
            return false;
    }
    if (options)
        for (const std::string& e : options->deviceExtensions)
            if (!contains(exts, e.c_str())) return false;
    uint32_t n = 0;
    vk.GetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vk.GetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
    for (uint32_t i = 0; i < n; ++i) {
        VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
        if ((families[i].queueFlags & need) == need && families[i].timestampValidBits > 0 &&
            (!options || !options->queueFilter || options->queueFilter(instance, pd, i))) {
            *family = i;
            return true;
        }
    }
    return false;
}

int typeScore(VkPhysicalDeviceType t) {
    switch (t) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
        default: return 0;
    }
}

}  // namespace

uint64_t Context::validationMessageCount() { return gValidationMessages.load(); }

Context::Context(const ContextOptions& options) : lostAt_(options.deviceLostAtSubmission) {
    validation_ = options.validation;
    ledger_ = std::make_unique<MemoryLedger>(options.memoryBudgetBytes);
    try {
        createInstance(options.getInstanceProcAddr ? options.getInstanceProcAddr : vkGetInstanceProcAddr,
                       options.instanceExtensions);
        pickPhysicalDevice(options);
        createDevice(options.deviceExtensions);
    } catch (...) {
        destroyOwned();  // a constructor that throws runs no destructor
        throw;
    }
}

Context::Context(const HostDevice& host, const ContextOptions& options)
    : owned_(false), lostAt_(options.deviceLostAtSubmission) {
    ledger_ = std::make_unique<MemoryLedger>(options.memoryBudgetBytes);
    const auto need = [](bool ok, const char* what) {
        if (!ok) throw Error(std::string("the host device description lacks ") + what);
    };
    need(host.instance, "the VkInstance");
    need(host.physicalDevice, "the VkPhysicalDevice");
    need(host.device, "the VkDevice");
    need(host.queue, "the VkQueue");
    need(host.getInstanceProcAddr && host.getDeviceProcAddr, "vkGetInstanceProcAddr / vkGetDeviceProcAddr");
    if (host.apiVersion < VK_API_VERSION_1_2)
        throw Error("the host device must be Vulkan 1.2 or later (apiVersion " + std::to_string(VK_API_VERSION_MAJOR(host.apiVersion)) +
                    "." + std::to_string(VK_API_VERSION_MINOR(host.apiVersion)) + ")");
    std::string missing;
    if (!hasRequiredFeatures(host.enabledFeatures, &missing))
        throw Error("the host device was created without " + missing + " (enable it in VkPhysicalDeviceVulkan13Features "
                    "or its KHR feature struct)");
    instance_ = host.instance;
    physical_ = host.physicalDevice;
    device_ = host.device;
    queue_ = host.queue;
    queueFamily_ = host.queueFamily;
    vk_.loadInstance(instance_, host.getInstanceProcAddr);
    uint32_t n = 0;
    vk_.GetPhysicalDeviceQueueFamilyProperties(physical_, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vk_.GetPhysicalDeviceQueueFamilyProperties(physical_, &n, families.data());
    const VkQueueFlags graphicsCompute = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    if (queueFamily_ >= n || (families[queueFamily_].queueFlags & graphicsCompute) != graphicsCompute)
        throw Error("queue family " + std::to_string(queueFamily_) + " of the host device lacks graphics and compute");
    if (families[queueFamily_].timestampValidBits == 0)
        throw Error("queue family " + std::to_string(queueFamily_) + " of the host device has no timestamps");
    readProperties();
    apiVersion_ = std::min(host.apiVersion, uint32_t(VK_API_VERSION_1_3));
    pipelineStatistics_ = host.enabledFeatures && host.enabledFeatures->features.pipelineStatisticsQuery;
    // Debug labels stay off: whether the host enabled VK_EXT_debug_utils cannot be asked of its instance.
    vk_.loadDevice(device_, host.getDeviceProcAddr);
    loadDeviceFunctions();
}

Context::~Context() { destroyOwned(); }

void Context::destroyOwned() {
    if (!owned_) return;  // the host's handles are the host's
    // Only what was made, and only with functions already resolved: a failed load leaves some null.
    if (device_ && vk_.DeviceWaitIdle) vk_.DeviceWaitIdle(device_);
    if (device_ && vk_.DestroyDevice) vk_.DestroyDevice(device_, nullptr);
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vk_.GetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_ && vk_.DestroyInstance) vk_.DestroyInstance(instance_, nullptr);
    device_ = VK_NULL_HANDLE;
    messenger_ = VK_NULL_HANDLE;
    instance_ = VK_NULL_HANDLE;
}

void Context::createInstance(PFN_vkGetInstanceProcAddr getInstanceProcAddr,
                             const std::vector<std::string>& extraExtensions) {
    vk_.loadGlobal(getInstanceProcAddr);
    const char* kValidation = "VK_LAYER_KHRONOS_validation";
    if (!vk_.CreateInstance || !vk_.EnumerateInstanceLayerProperties || !vk_.EnumerateInstanceExtensionProperties)
        throw Error("the Vulkan loader does not provide vkCreateInstance");
    if (validation_ && !hasLayer(vk_, kValidation))
        throw Error("Vulkan validation was requested but VK_LAYER_KHRONOS_validation is not installed "
                    "(apt-get install vulkan-validationlayers)");
    debugUtils_ = hasInstanceExtension(vk_, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    if (validation_) layers.push_back(kValidation);
    if (debugUtils_) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    for (const std::string& e : extraExtensions) {
        if (!hasInstanceExtension(vk_, e.c_str()))
            throw Error("the Vulkan loader and drivers do not provide the instance extension " + e);
        extensions.push_back(e.c_str());
    }

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "impasto";
    app.pEngineName = "impasto";
    app.apiVersion = VK_API_VERSION_1_3;

    // Synchronization validation is off by default in the layer because it is slow; tests want it.
    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;

    VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messengerInfo.pfnUserCallback = onDebugMessage;
    if (validation_) features.pNext = debugUtils_ ? &messengerInfo : nullptr;

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pNext = validation_ ? &features : nullptr;
    info.pApplicationInfo = &app;
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    check(vk_.CreateInstance(&info, nullptr, &instance_), "creating the Vulkan instance");
    vk_.loadInstance(instance_, getInstanceProcAddr);

    if (validation_ && debugUtils_) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vk_.GetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        check(create(instance_, &messengerInfo, nullptr, &messenger_), "creating the debug messenger");
    }
}

void Context::pickPhysicalDevice(const ContextOptions& options) {
    const std::string& wanted = options.device;
    const bool extra = !options.deviceExtensions.empty() || options.queueFilter;
    uint32_t n = 0;
    check(vk_.EnumeratePhysicalDevices(instance_, &n, nullptr), "listing Vulkan devices");
    std::vector<VkPhysicalDevice> devices(n);
    check(vk_.EnumeratePhysicalDevices(instance_, &n, devices.data()), "listing Vulkan devices");
    if (devices.empty())
        throw Error("no Vulkan device found (install mesa-vulkan-drivers for the CPU driver lavapipe)");

    int best = -1, bestScore = -1;
    std::string names, withoutExtra;
    for (uint32_t i = 0; i < n; ++i) {
        VkPhysicalDeviceProperties p;
        vk_.GetPhysicalDeviceProperties(devices[i], &p);
        names += (names.empty() ? "" : ", ") + std::to_string(i) + ": " + p.deviceName;
        uint32_t family;
        if (!usable(vk_, devices[i], &family, instance_, &options)) {
            if (extra && usable(vk_, devices[i], &family)) withoutExtra += (withoutExtra.empty() ? "" : ", ") + std::string(p.deviceName);
            continue;
        }
        bool chosen = wanted.empty() || wanted == std::to_string(i) ||
                      std::string(p.deviceName).find(wanted) != std::string::npos;
        if (!chosen) continue;
        int score = typeScore(p.deviceType);
        if (score > bestScore) best = int(i), bestScore = score;
    }
    if (best < 0) {
        if (!withoutExtra.empty())
            throw Error("no Vulkan device can present to the window (" + withoutExtra +
                        ": no queue with graphics, compute and presentation, or no swapchain)");
        if (!wanted.empty()) throw UsageError("no usable Vulkan device matches '" + wanted + "' (devices: " + names + ")");
        throw Error("no Vulkan 1.2+ device with graphics, compute, synchronization2 and dynamic rendering (devices: " +
                    names + ")");
    }
    physical_ = devices[size_t(best)];
    usable(vk_, physical_, &queueFamily_, instance_, &options);
    readProperties();
    apiVersion_ = std::min(properties_.apiVersion, uint32_t(VK_API_VERSION_1_3));
}

void Context::readProperties() {
    vk_.GetPhysicalDeviceProperties(physical_, &properties_);
    vk_.GetPhysicalDeviceMemoryProperties(physical_, &memory_);
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vk_.GetPhysicalDeviceProperties2(physical_, &props2);
    driverInfo_ = std::string(driver.driverName) + " " + driver.driverInfo;
}

void Context::createDevice(const std::vector<std::string>& extraExtensions) {
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queueInfo.queueFamilyIndex = queueFamily_;
    queueInfo.queueCount = 1;
    queueInfo.pQueuePriorities = &priority;

    const bool core13 = apiVersion_ >= VK_API_VERSION_1_3;
    std::vector<const char*> extensions;
    if (!core13) {
        extensions.push_back(VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME);
        extensions.push_back(VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME);
    }
    for (const std::string& e : extraExtensions) extensions.push_back(e.c_str());
    VkPhysicalDeviceSynchronization2Features sync2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES};
    sync2.synchronization2 = VK_TRUE;
    VkPhysicalDeviceDynamicRenderingFeatures dynamic{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES,
                                                     &sync2};
    dynamic.dynamicRendering = VK_TRUE;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &dynamic};
    // Fragment counts for the benchmark (StrokeRenderer's FragmentQueries), only where supported.
    VkPhysicalDeviceFeatures supported{};
    vk_.GetPhysicalDeviceFeatures(physical_, &supported);
    features.features.pipelineStatisticsQuery = supported.pipelineStatisticsQuery;
    pipelineStatistics_ = supported.pipelineStatisticsQuery == VK_TRUE;

    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queueInfo;
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    check(vk_.CreateDevice(physical_, &info, nullptr, &device_), "creating the Vulkan device");
    vk_.loadDevice(device_, reinterpret_cast<PFN_vkGetDeviceProcAddr>(
                                vk_.GetInstanceProcAddr(instance_, "vkGetDeviceProcAddr")));
    vk_.GetDeviceQueue(device_, queueFamily_, 0, &queue_);

    loadDeviceFunctions();
}

void Context::loadDeviceFunctions() {
    const PFN_vkGetInstanceProcAddr instanceProc = vk_.GetInstanceProcAddr;
    const PFN_vkGetDeviceProcAddr deviceProc = vk_.GetDeviceProcAddr;
    const bool core13 = apiVersion_ >= VK_API_VERSION_1_3;
    auto load = [&](const char* core, const char* khr) {
        PFN_vkVoidFunction f = core13 ? deviceProc(device_, core) : nullptr;
        if (!f) f = deviceProc(device_, khr);
        if (!f) throw Error(std::string("the Vulkan driver does not provide ") + core);
        return f;
    };
    fn_.cmdPipelineBarrier2 =
        reinterpret_cast<PFN_vkCmdPipelineBarrier2>(load("vkCmdPipelineBarrier2", "vkCmdPipelineBarrier2KHR"));
    fn_.cmdWriteTimestamp2 =
        reinterpret_cast<PFN_vkCmdWriteTimestamp2>(load("vkCmdWriteTimestamp2", "vkCmdWriteTimestamp2KHR"));
    fn_.cmdSetEvent2 = reinterpret_cast<PFN_vkCmdSetEvent2>(load("vkCmdSetEvent2", "vkCmdSetEvent2KHR"));
    fn_.cmdBeginRendering =
        reinterpret_cast<PFN_vkCmdBeginRendering>(load("vkCmdBeginRendering", "vkCmdBeginRenderingKHR"));
    fn_.cmdEndRendering = reinterpret_cast<PFN_vkCmdEndRendering>(load("vkCmdEndRendering", "vkCmdEndRenderingKHR"));
    if (debugUtils_) {
        fn_.cmdBeginLabel = reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(
            instanceProc(instance_, "vkCmdBeginDebugUtilsLabelEXT"));
        fn_.cmdEndLabel = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(
            instanceProc(instance_, "vkCmdEndDebugUtilsLabelEXT"));
        fn_.setObjectName = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
            instanceProc(instance_, "vkSetDebugUtilsObjectNameEXT"));
    }
}

bool hasRequiredFeatures(const VkPhysicalDeviceFeatures2* enabled, std::string* missing) {
    bool sync2 = false, dynamicRendering = false;
    for (auto* s = enabled ? static_cast<const VkBaseInStructure*>(enabled->pNext) : nullptr; s; s = s->pNext) {
        switch (s->sType) {
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES: {
                auto* f = reinterpret_cast<const VkPhysicalDeviceVulkan13Features*>(s);
                sync2 |= f->synchronization2 == VK_TRUE;
                dynamicRendering |= f->dynamicRendering == VK_TRUE;
                break;
            }
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES:
                sync2 |= reinterpret_cast<const VkPhysicalDeviceSynchronization2Features*>(s)->synchronization2 == VK_TRUE;
                break;
            case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES:
                dynamicRendering |=
                    reinterpret_cast<const VkPhysicalDeviceDynamicRenderingFeatures*>(s)->dynamicRendering == VK_TRUE;
                break;
            default: break;
        }
    }
    if (missing)
        *missing = !enabled        ? "an enabledFeatures chain (synchronization2, dynamicRendering)"
                   : !sync2        ? "the synchronization2 feature"
                   : !dynamicRendering ? "the dynamicRendering feature"
                                       : "";
    return sync2 && dynamicRendering;
}

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags wanted) const {
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
        if ((typeBits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    throw Error("the Vulkan device has no memory type with the needed properties");
}

void Context::setName(VkObjectType type, uint64_t handle, const char* name) const {
    if (!fn_.setObjectName || !name) return;
    VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    info.objectType = type;
    info.objectHandle = handle;
    info.pObjectName = name;
    fn_.setObjectName(device_, &info);
}

}  // namespace impasto::gpu
