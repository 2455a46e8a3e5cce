// The apps' shared start-up: OpenBLAS's idle thread pool (loaded with OpenImageIO's dependencies)
// is stopped before rendering.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <filesystem>

#include "apps/options.h"
#include "common/error.h"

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

TEST(Options, IsolateFeatureKeepsOneEffect) {
    // drt-stats' and drt-error's --feature: every distribution effect but the named one is turned off,
    // after the frame is posed (posing sets the camera's lens and shutter from its path again).
    drt::Scene base = drt::loadScene(std::string(DRT_SOURCE_DIR) + "/scenes/sampling.json");
    ASSERT_GT(base.camera.aperture, 0.0f);
    ASSERT_GT(base.lights.at(0).size.x, 0.0f);
    drt::Scene dof = base, shadows = base;
    drt::isolateFeature(dof, "dof", -1);
    drt::isolateFeature(shadows, "soft-shadows", -1);
    EXPECT_EQ(dof.camera.aperture, base.camera.aperture);
    EXPECT_EQ(dof.lights[0].size, glm::vec2(0.0f));
    EXPECT_EQ(shadows.camera.aperture, 0.0f);
    EXPECT_EQ(shadows.lights[0].size, base.lights[0].size);
    for (const drt::Material& m : shadows.materials)
        EXPECT_EQ(m.glossExponent, 0.0f);
    EXPECT_EQ(shadows.camera.shutterClose, shadows.camera.shutterOpen);
    drt::Scene bad = base;
    EXPECT_THROW(drt::isolateFeature(bad, "bokeh", -1), drt::Error);
}
