#pragma once
#include <memory>
#include <vector>

#include "apps/view/render_loop.h"

namespace drt::view {

/// drt-view --bench: the window's passes against the same passes without the window (the
/// baseline of its overhead), in phases of one second alternating with the window's, so that the
/// machine's changes of pace hit both alike. A phase is timed from the first pass done inside it to
/// the last one the window received, by the passes' own times (a pass finished before the phase
/// began, or while the phase was ending, counts in none), and the CPU clocks are read as those passes
/// arrive.
class ViewBench {
  public:
    static constexpr double kPhase = 1.0; // seconds
    ViewBench(const Scene& scene, const Options& o);
    /// A pass the window received.
    void onPass(const Published& shown);
    /// Ends the window's phase when its second is up (then a phase rendering alone, the render
    /// thread paused); true once every round is done.
    bool endPhaseIfDue(RenderLoop& loop);
    /// The frames per second, overheads and CPU per frame, on stdout.
    void report(const Options& o) const;

  private:
    struct PhaseMark {
        uint64_t passes = 0;
        Clock::time_point at;
        double threadCpu = 0.0, processCpu = 0.0;
    };
    std::unique_ptr<Renderer> renderer_;
    std::unique_ptr<Progressive> alone_;
    Image mean_;
    int rounds_ = 0, round_ = 0;
    uint64_t windowPasses_ = 0, alonePasses_ = 0;
    bool phaseHasFirst_ = false;
    PhaseMark phaseFirst_, phaseLast_;
    double windowSeconds_ = 0.0, aloneSeconds_ = 0.0;
    Clock::time_point phaseStart_ = Clock::now();
    double windowCpu_ = 0.0; // the window's thread, in window phases
    double windowProcessCpu_ = 0.0, aloneProcessCpu_ = 0.0;
    std::vector<double> roundOverheads_;
};

} // namespace drt::view
