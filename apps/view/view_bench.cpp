#include "apps/view/view_bench.h"

#include "apps/options.h"

#include <algorithm>
#include <cstdio>

namespace drt::view {

ViewBench::ViewBench(const Scene& scene, const Options& o) : rounds_(o.benchRounds) {
    renderer_ = std::make_unique<Renderer>(scene);
    RenderSettings rs = o.render;
    rs.mode = o.mode == "naive" ? RenderMode::Naive : RenderMode::Packet;
    alone_ = std::make_unique<Progressive>(rs, o.perFrame, o.stillSpp());
    alone_->pass(*renderer_, mean_); // warm-up
}

void ViewBench::onPass(const Published& shown) {
    if (shown.finishedAt <= phaseStart_) return;
    PhaseMark m{shown.passes, shown.finishedAt, threadCpuSeconds(), processCpuSeconds()};
    if (!phaseHasFirst_) phaseFirst_ = m, phaseHasFirst_ = true;
    phaseLast_ = m;
}

bool ViewBench::endPhaseIfDue(RenderLoop& loop) {
    if (std::chrono::duration<double>(Clock::now() - phaseStart_).count() <= kPhase) return false;
    // End of a window phase: its shown passes, then a phase of passes without the window.
    uint64_t wp = phaseHasFirst_ ? phaseLast_.passes - phaseFirst_.passes : 0, ap = 0;
    double ws = phaseHasFirst_ ? std::chrono::duration<double>(phaseLast_.at - phaseFirst_.at).count() : 0.0;
    windowSeconds_ += ws;
    windowPasses_ += wp;
    if (wp > 0) {
        windowCpu_ += phaseLast_.threadCpu - phaseFirst_.threadCpu;
        windowProcessCpu_ += phaseLast_.processCpu - phaseFirst_.processCpu;
    }
    loop.pause(true); // after the pass in flight: its CPU is in neither phase
    // The first pass alone is not timed (as the window phase's first), the rest are.
    if (alone_->finished()) alone_->restart();
    alone_->pass(*renderer_, mean_);
    double aloneCpu0 = processCpuSeconds();
    auto t0 = Clock::now();
    while (std::chrono::duration<double>(Clock::now() - t0).count() < kPhase) {
        if (alone_->finished()) alone_->restart(); // as the window's view does under --bench
        alone_->pass(*renderer_, mean_), ++ap;
    }
    double as = std::chrono::duration<double>(Clock::now() - t0).count();
    aloneProcessCpu_ += processCpuSeconds() - aloneCpu0;
    alonePasses_ += ap;
    aloneSeconds_ += as;
    // This round's overhead, from its two adjacent phases.
    if (wp > 0 && ap > 0) roundOverheads_.push_back(100.0 * ((double(ap) / as) / (double(wp) / ws) - 1.0));
    bool done = ++round_ == rounds_;
    phaseStart_ = Clock::now();
    phaseHasFirst_ = false;
    loop.pause(false);
    return done;
}

void ViewBench::report(const Options& o) const {
    double shownFps = double(windowPasses_) / std::max(windowSeconds_, 1e-9);
    double aloneFps = double(alonePasses_) / std::max(aloneSeconds_, 1e-9);
    std::printf("drt-view --bench: %s %dx%d, %d spp per frame: %.1f frames/s in the window, %.1f frames/s "
                "rendering alone (window overhead %.1f%%; %d alternating phases of %.0f s each)\n",
                o.scene.c_str(), o.render.width, o.render.height, o.perFrame, shownFps, aloneFps,
                shownFps > 0 ? 100.0 * (aloneFps / shownFps - 1.0) : 0.0, rounds_, kPhase);
    auto [lowest, highest] = std::minmax_element(roundOverheads_.begin(), roundOverheads_.end());
    bool rounds = !roundOverheads_.empty();
    std::printf("drt-view --bench: window overhead per round (adjacent phases) median %.1f%%, range %.1f%% "
                "to "
                "%.1f%%; the window thread's CPU %.2f ms per shown frame (display conversion, upload, panel, "
                "swap; the GL driver's own threads not included)\n",
                rounds ? median(roundOverheads_) : 0.0, rounds ? *lowest : 0.0, rounds ? *highest : 0.0,
                windowPasses_ > 0 ? 1e3 * windowCpu_ / double(windowPasses_) : 0.0);
    // What the window costs in CPU, independent of how fast the machine runs at the moment: the
    // process's CPU per frame in the window phases less that per frame rendered alone.
    double windowPerFrame = windowPasses_ > 0 ? 1e3 * windowProcessCpu_ / double(windowPasses_) : 0.0;
    double alonePerFrame = alonePasses_ > 0 ? 1e3 * aloneProcessCpu_ / double(alonePasses_) : 0.0;
    std::printf("drt-view --bench: the process's CPU per frame %.2f ms in the window, %.2f ms alone: "
                "the window "
                "adds %.2f ms (%.1f%%; the GL driver's threads included, the X server not)\n",
                windowPerFrame, alonePerFrame, windowPerFrame - alonePerFrame,
                alonePerFrame > 0 ? 100.0 * (windowPerFrame / alonePerFrame - 1.0) : 0.0);
}

} // namespace drt::view
