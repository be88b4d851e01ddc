// One command buffer, its pool and a fence: record, submit, wait. Enough for "own device" mode,
// where Impasto drives the queue itself.
#pragma once

#include <vulkan/vulkan.h>

#include "gpu/context.hpp"
#include "gpu/handle.hpp"

namespace impasto::gpu {

class CommandRecorder {
public:
    explicit CommandRecorder(const Context& ctx);
    ~CommandRecorder();
    CommandRecorder(const CommandRecorder&) = delete;
    CommandRecorder& operator=(const CommandRecorder&) = delete;

    VkCommandBuffer begin();          // waits for the previous submission to finish first
    // what = the stage named in errors, e.g. "tensor field".
    void submit(const char* what);    // returns at once; the CPU may work while the GPU runs
    void wait(const char* what);      // until the last submission has finished
    void submitAndWait(const char* what) {
        submit(what);
        wait(what);
    }

private:
    const Context& ctx_;
    CommandPoolHandle pool_;  // frees cmd_ with it
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    FenceHandle fence_;
    bool pending_ = false;  // a submission the fence will signal has not been waited for
};

// Brackets a region of commands with a VK_EXT_debug_utils label (RenderDoc and validation messages name it).
class DebugLabel {
public:
    DebugLabel(const Context& ctx, VkCommandBuffer cmd, const char* name);
    ~DebugLabel();
    DebugLabel(const DebugLabel&) = delete;
    DebugLabel& operator=(const DebugLabel&) = delete;

private:
    const Context& ctx_;
    VkCommandBuffer cmd_;
};

}  // namespace impasto::gpu
