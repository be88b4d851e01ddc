#include "gpu/resources.hpp"

#include <string>

#include "gpu/check.hpp"

namespace impasto::gpu {
namespace {

std::string allocating(VkDeviceSize size, const char* name) {
    return "allocating " + std::to_string((size + 1023) >> 10) + " KiB of GPU memory for '" + name + "'";
}

// Charged to the context's ledger first, so a budget fails the same way the driver does.
VkDeviceMemory allocate(const Context& ctx, VkMemoryRequirements req, VkMemoryPropertyFlags flags,
                        const char* name) {
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = ctx.findMemoryType(req.memoryTypeBits, flags);
    ctx.memoryLedger().take(req.size, allocating(req.size, name));
    VkDeviceMemory memory = VK_NULL_HANDLE;
    const VkResult r = ctx.vk().AllocateMemory(ctx.device(), &info, nullptr, &memory);
    if (r != VK_SUCCESS) {
        ctx.memoryLedger().give(req.size);
        throw VulkanError(r, allocating(req.size, name));
    }
    return memory;
}

}  // namespace

void MemoryLedger::take(uint64_t bytes, const std::string& what) {
    const uint64_t before = used_.fetch_add(bytes);
    if (budget_ != 0 && before + bytes > budget_) {
        used_ -= bytes;
        throw VulkanError(VK_ERROR_OUT_OF_DEVICE_MEMORY, what + " (budget " + std::to_string(budget_ >> 20) + " MiB, " +
                                                             std::to_string(before >> 20) + " MiB in use)");
    }
}

Buffer::Buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use, const char* name)
    : vk_(&ctx.vk()), device_(ctx.device()), size_(size) {
    try {
        create(ctx, usage, use, name);
    } catch (...) {
        reset();  // a constructor that throws runs no destructor: free what was made
        throw;
    }
}

void Buffer::create(const Context& ctx, VkBufferUsageFlags usage, MemoryUse use, const char* name) {
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size_;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    check(ctx.vk().CreateBuffer(device_, &info, nullptr, &buffer_), (std::string("creating buffer '") + name + "'").c_str());
    ctx.setName(VK_OBJECT_TYPE_BUFFER, uint64_t(buffer_), name);

    VkMemoryRequirements req;
    ctx.vk().GetBufferMemoryRequirements(device_, buffer_, &req);
    VkMemoryPropertyFlags flags = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    if (use == MemoryUse::Upload) flags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    if (use == MemoryUse::Readback) {
        // Cached memory makes CPU reads fast; fall back to plain coherent memory where there is none.
        VkMemoryPropertyFlags cached = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT |
                                       VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
        try {
            ctx.findMemoryType(req.memoryTypeBits, cached);
            flags = cached;
        } catch (const Error&) {
            flags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
        }
    }
    memory_ = allocate(ctx, req, flags, name);
    ledger_ = &ctx.memoryLedger();
    allocated_ = req.size;
    check(ctx.vk().BindBufferMemory(device_, buffer_, memory_, 0), "binding buffer memory");
    if (use != MemoryUse::Device) check(ctx.vk().MapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "mapping a buffer");
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        reset();
        std::swap(device_, o.device_);
        std::swap(vk_, o.vk_);
        std::swap(buffer_, o.buffer_);
        std::swap(memory_, o.memory_);
        std::swap(size_, o.size_);
        std::swap(mapped_, o.mapped_);
        std::swap(ledger_, o.ledger_);
        std::swap(allocated_, o.allocated_);
    }
    return *this;
}

void Buffer::reset() {
    if (!device_) return;
    if (buffer_) vk_->DestroyBuffer(device_, buffer_, nullptr);
    if (memory_) vk_->FreeMemory(device_, memory_, nullptr);  // unmaps implicitly
    if (ledger_) ledger_->give(allocated_);
    ledger_ = nullptr;
    allocated_ = 0;
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    mapped_ = nullptr;
    device_ = VK_NULL_HANDLE;
}

Image::Image(const Context& ctx, uint32_t width, uint32_t height, uint32_t layers, VkFormat format,
             VkImageUsageFlags usage, const char* name)
    : vk_(&ctx.vk()), device_(ctx.device()), format_(format), width_(width), height_(height), layers_(layers) {
    try {
        create(ctx, usage, name);
    } catch (...) {
        reset();  // a constructor that throws runs no destructor: free what was made
        throw;
    }
}

void Image::create(const Context& ctx, VkImageUsageFlags usage, const char* name) {
    const uint32_t width = width_, height = height_, layers = layers_;
    const VkFormat format = format_;
    uint32_t limit = ctx.properties().limits.maxImageDimension2D;
    if (width > limit || height > limit)
        throw Error(std::to_string(width) + "x" + std::to_string(height) + " exceeds the device's maxImageDimension2D (" +
                    std::to_string(limit) + "): use a smaller --size");
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {width, height, 1};
    info.mipLevels = 1;
    info.arrayLayers = layers;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    check(ctx.vk().CreateImage(device_, &info, nullptr, &image_), (std::string("creating image '") + name + "'").c_str());
    ctx.setName(VK_OBJECT_TYPE_IMAGE, uint64_t(image_), name);

    VkMemoryRequirements req;
    ctx.vk().GetImageMemoryRequirements(device_, image_, &req);
    memory_ = allocate(ctx, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, name);
    ledger_ = &ctx.memoryLedger();
    allocated_ = req.size;
    check(ctx.vk().BindImageMemory(device_, image_, memory_, 0), "binding image memory");

    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = image_;
    view.viewType = layers > 1 ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D;
    view.format = format;
    view.subresourceRange = {aspectOf(format), 0, 1, 0, layers};
    check(ctx.vk().CreateImageView(device_, &view, nullptr, &view_), "creating an image view");
}

Image& Image::operator=(Image&& o) noexcept {
    if (this != &o) {
        reset();
        std::swap(device_, o.device_);
        std::swap(vk_, o.vk_);
        std::swap(image_, o.image_);
        std::swap(view_, o.view_);
        std::swap(memory_, o.memory_);
        std::swap(format_, o.format_);
        std::swap(width_, o.width_);
        std::swap(height_, o.height_);
        std::swap(layers_, o.layers_);
        std::swap(ledger_, o.ledger_);
        std::swap(allocated_, o.allocated_);
    }
    return *this;
}

void Image::reset() {
    if (!device_) return;
    if (view_) vk_->DestroyImageView(device_, view_, nullptr);
    if (image_) vk_->DestroyImage(device_, image_, nullptr);
    if (memory_) vk_->FreeMemory(device_, memory_, nullptr);
    if (ledger_) ledger_->give(allocated_);
    ledger_ = nullptr;
    allocated_ = 0;
    view_ = VK_NULL_HANDLE;
    image_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    device_ = VK_NULL_HANDLE;
}

}  // namespace impasto::gpu
