// A frei0r host as small as one can be, for the plugin test: it loads a filter plugin the way MLT and
// ffmpeg do (dlopen, f0r_init, f0r_construct), leaves its parameters at their defaults, and filters
// raw RGBA frames from stdin to stdout, each at a time it chooses, so that the plugin's reading of
// time is tested whatever times the installed ffmpeg passes.
//   impasto_frei0r_host PLUGIN.so WIDTH HEIGHT SECONDS_PER_FRAME [SKIP_FROM SKIP_TO]
// Frame n of the input is shown at n * SECONDS_PER_FRAME (0: every frame at the same time, as a host
// without times shows them); frames SKIP_FROM .. SKIP_TO - 1 are read and not handed over (a jump).
// Exits 1 with a line on stderr if the plugin cannot be loaded or is not an RGBA filter.
#include <dlfcn.h>
#include <frei0r.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

using InitFn = int (*)();
using DeinitFn = void (*)();
using InfoFn = void (*)(f0r_plugin_info_t*);
using ConstructFn = f0r_instance_t (*)(unsigned int, unsigned int);
using DestructFn = void (*)(f0r_instance_t);
using UpdateFn = void (*)(f0r_instance_t, double, const uint32_t*, uint32_t*);

void* symbol(void* plugin, const char* name) {
    void* s = dlsym(plugin, name);
    if (!s) {
        fprintf(stderr, "frei0r_host: the plugin has no %s\n", name);
        std::exit(1);
    }
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 5 && argc != 7) {
        fprintf(stderr, "usage: frei0r_host PLUGIN.so WIDTH HEIGHT SECONDS_PER_FRAME [SKIP_FROM SKIP_TO]\n");
        return 2;
    }
    const unsigned width = unsigned(atoi(argv[2])), height = unsigned(atoi(argv[3]));
    const double step = atof(argv[4]);
    const long skipFrom = argc == 7 ? atol(argv[5]) : -1, skipTo = argc == 7 ? atol(argv[6]) : -1;
    void* plugin = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!plugin) {
        fprintf(stderr, "frei0r_host: %s\n", dlerror());
        return 1;
    }
    if (!reinterpret_cast<InitFn>(symbol(plugin, "f0r_init"))()) {
        fprintf(stderr, "frei0r_host: f0r_init failed\n");
        return 1;
    }
    f0r_plugin_info_t info;
    reinterpret_cast<InfoFn>(symbol(plugin, "f0r_get_plugin_info"))(&info);
    if (info.plugin_type != F0R_PLUGIN_TYPE_FILTER || info.color_model != F0R_COLOR_MODEL_RGBA8888) {
        fprintf(stderr, "frei0r_host: %s is not an RGBA8888 filter\n", info.name);
        return 1;
    }
    f0r_instance_t instance = reinterpret_cast<ConstructFn>(symbol(plugin, "f0r_construct"))(width, height);
    if (!instance) {
        fprintf(stderr, "frei0r_host: f0r_construct failed\n");
        return 1;
    }
    const auto update = reinterpret_cast<UpdateFn>(symbol(plugin, "f0r_update"));
    const size_t bytes = size_t(width) * height * 4;
    std::vector<uint32_t> in(bytes / 4), out(bytes / 4);
    int status = 0;
    for (long n = 0; fread(in.data(), 1, bytes, stdin) == bytes; ++n) {
        if (n >= skipFrom && n < skipTo) continue;
        update(instance, double(n) * step, in.data(), out.data());
        if (fwrite(out.data(), 1, bytes, stdout) != bytes) {
            fprintf(stderr, "frei0r_host: cannot write frame %ld\n", n);
            status = 1;
            break;
        }
    }
    reinterpret_cast<DestructFn>(symbol(plugin, "f0r_destruct"))(instance);
    reinterpret_cast<DeinitFn>(symbol(plugin, "f0r_deinit"))();
    return status;
}
