#include "gpu/dispatch.hpp"

#include <string>

#include "base/error.hpp"

namespace impasto::gpu {
namespace {

template <class Fn>
void resolve(Fn& slot, PFN_vkVoidFunction f, const char* name) {
    if (!f) throw Error(std::string("the Vulkan driver does not provide vk") + name);
    slot = reinterpret_cast<Fn>(f);
}

}  // namespace

void Dispatch::loadGlobal(PFN_vkGetInstanceProcAddr getInstanceProcAddr) {
#define IMPASTO_VK_LOAD(name) name = reinterpret_cast<PFN_vk##name>(getInstanceProcAddr(VK_NULL_HANDLE, "vk" #name));
    IMPASTO_VK_GLOBAL_FUNCTIONS(IMPASTO_VK_LOAD)
#undef IMPASTO_VK_LOAD
}

void Dispatch::loadInstance(VkInstance instance, PFN_vkGetInstanceProcAddr getInstanceProcAddr) {
    GetInstanceProcAddr = getInstanceProcAddr;
#define IMPASTO_VK_LOAD(name) resolve(name, GetInstanceProcAddr(instance, "vk" #name), #name);
    IMPASTO_VK_INSTANCE_FUNCTIONS(IMPASTO_VK_LOAD)
#undef IMPASTO_VK_LOAD
}

void Dispatch::loadDevice(VkDevice device, PFN_vkGetDeviceProcAddr getDeviceProcAddr) {
    GetDeviceProcAddr = getDeviceProcAddr;
#define IMPASTO_VK_LOAD(name) resolve(name, getDeviceProcAddr(device, "vk" #name), #name);
    IMPASTO_VK_DEVICE_FUNCTIONS(IMPASTO_VK_LOAD)
#undef IMPASTO_VK_LOAD
}

}  // namespace impasto::gpu
