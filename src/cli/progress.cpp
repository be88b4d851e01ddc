#include "cli/progress.hpp"

namespace impasto::cli {

void Progress::frame(int done) {
    if (!enabled_) return;
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double fps = seconds > 0 ? done / seconds : 0;
    if (total_ > 0) {
        double eta = fps > 0 ? (total_ - done) / fps : 0;
        std::fprintf(stderr, "\rimpasto: frame %d/%d  %.2f fps  ETA %.0f s   ", done, total_, fps, eta);
    } else {
        std::fprintf(stderr, "\rimpasto: frame %d  %.2f fps   ", done, fps);
    }
    std::fflush(stderr);
    printed_ = true;
}

void Progress::done() {
    if (printed_) std::fprintf(stderr, "\n");
    printed_ = false;
}

}  // namespace impasto::cli
