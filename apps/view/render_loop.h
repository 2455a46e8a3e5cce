#pragma once
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "apps/view/view.h"

namespace drt::view {

/// The render thread's side: a Renderer, its progressive accumulation, and the controls it last applied.
class RenderLoop {
  public:
    RenderLoop(Scene scene, const Options& o) : scene_(std::move(scene)), opt_(o) {
        renderer_ = std::make_unique<Renderer>(scene_);
        controls_.camera = scene_.camera;
        controls_.perFrame = o.perFrame;
        controls_.naive = o.mode == "naive";
        controls_.sampler = o.render.sampler;
        controls_.tiling = o.render.tiling;
        controls_.frame = scene_.frame;
        controls_.sky = scene_.sky;
        applied_.sky = scene_.sky;
        exposure_ = scene_.camera.exposure;
        thread_ = std::thread([this] { run(); });
    }
    ~RenderLoop() { stop(); }

    void stop();
    /// The controls to edit (call changed() after).
    Controls controls();
    void set(const Controls& c);
    /// Pauses rendering (returns once the pass in flight is done) or resumes it: --bench measures
    /// the same passes without the window between the window's phases.
    void pause(bool on);
    /// Asks for the depth under a film position; answered after the next pass (focusAnswer).
    void requestFocus(glm::vec2 film);
    /// True when no focus request waits and the controls are still those of generation `g` (a
    /// pass of generation g shows the view as it now stands).
    bool settled(uint64_t g);
    bool latest(Published& out, uint64_t& seen);
    const Scene& scene() const { return scene_; }
    /// The exposure the next passes' display images are made with (the panel's).
    void setExposure(float ev) { exposure_.store(ev, std::memory_order_relaxed); }
    std::string error();

  private:
    void apply(const Controls& c);

    void run();

    Scene scene_;
    Options opt_;
    std::unique_ptr<Renderer> renderer_;
    std::unique_ptr<Progressive> progressive_;
    std::mutex mutex_;
    std::condition_variable wake_, idle_;
    Controls controls_, applied_;
    uint64_t generation_ = 0;
    bool quit_ = false, hasFocusRequest_ = false, paused_ = false, busy_ = false;
    glm::vec2 focusRequest_{0.0f};
    float focusDepth_ = -1.0f;
    Published published_, next_; // the newest pass, and the buffer the next one is copied into
    std::atomic<float> exposure_{0.0f};
    std::string error_;
    std::thread thread_;
};

} // namespace drt::view
