// Built against an installed Impasto only (tests/install_consume_test.sh): the public header is
// enough to compile, libimpasto.so to link, and the API refuses a description without a device
// with a failing Result that says why, instead of crashing or throwing.
#include <impasto/impasto.hpp>

#include <cstdio>
#include <memory>

int main() {
    impasto::PostProcessDesc desc{};  // no instance, no device: create must refuse it
    std::unique_ptr<impasto::PostProcess> post;
    impasto::Result r = impasto::PostProcess::create(desc, post);
    if (r.ok() || r || r.message[0] == '\0' || r.status != impasto::Status::InvalidArgument || post) {
        std::fprintf(stderr, "consumer: create() without a device should fail with a message (ok=%d, message='%s', out=%s)\n",
                     int(r.ok()), r.message, post ? "set" : "empty");
        return 1;
    }
    std::printf("consumer: create() without a device fails as it should: %s (VkResult %d)\n", r.message,
                int(r.vkResult));
    return 0;
}
