// The apps' shared start-up: OpenBLAS's idle thread pool (loaded with OpenImageIO's dependencies)
// is stopped before rendering.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <filesystem>

#include "apps/options.h"

namespace {

int processThreads() {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator("/proc/self/task"))
        n += e.is_directory() ? 1 : 0;
    return n;
}

} // namespace

TEST(Options, StoppingIdleBlasThreadsEndsOpenBlasPool) {
    // OpenBLAS starts (threads - 1) server threads at load; after the call they are gone.
    using Count = int (*)();
    auto count = reinterpret_cast<Count>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    if (!count || count() < 2) GTEST_SKIP() << "OpenBLAS not loaded, or single-threaded here";
    int before = processThreads();
    drt::stopIdleBlasThreads();
    int after = processThreads();
    EXPECT_EQ(after, before - (count() - 1)) << "threads before " << before << ", after " << after;
    drt::stopIdleBlasThreads(); // a second call is harmless
    EXPECT_EQ(processThreads(), after);
}
