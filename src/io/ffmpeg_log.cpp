#include "io/ffmpeg_log.hpp"

#include <dlfcn.h>

#include <cstdarg>
#include <cstdio>
#include <deque>
#include <mutex>
#include <utility>

namespace impasto::ffmpeg_log {
namespace {

// libavutil/log.h, stable since FFmpeg 0.5: the callback's signature and the error level.
using Callback = void (*)(void*, int, const char*, va_list);
using SetCallback = void (*)(Callback);
constexpr int kAvLogError = 16;
constexpr size_t kKept = 32;  // the first error after any recent mark is still there

std::mutex gMutex;
uint64_t gCount = 0;
std::deque<std::pair<uint64_t, std::string>> gKept;  // (its number, 1-based; the line)

void onMessage(void*, int level, const char* format, va_list args) {
    if (level > kAvLogError || !format) return;
    char line[512];
    std::vsnprintf(line, sizeof line, format, args);
    std::string text(line);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
    if (text.empty()) return;
    std::lock_guard<std::mutex> lock(gMutex);
    gKept.emplace_back(++gCount, std::move(text));
    if (gKept.size() > kKept) gKept.pop_front();
}

}  // namespace

void install() {
    static const auto set = reinterpret_cast<SetCallback>(::dlsym(RTLD_DEFAULT, "av_log_set_callback"));
    if (set) set(onMessage);
}

uint64_t mark() {
    std::lock_guard<std::mutex> lock(gMutex);
    return gCount;
}

std::string firstSince(uint64_t mark) {
    std::lock_guard<std::mutex> lock(gMutex);
    for (const auto& [n, text] : gKept)
        if (n > mark) return text;
    return "";
}

}  // namespace impasto::ffmpeg_log
