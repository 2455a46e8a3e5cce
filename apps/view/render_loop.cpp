#include "apps/view/render_loop.h"

#include <algorithm>
#include <cstdio>

#define GL_SILENCE_DEPRECATION
#include <GLFW/glfw3.h>

namespace drt::view {

void RenderLoop::stop() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        quit_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
}

/// The controls to edit (call changed() after).
Controls RenderLoop::controls() {
    std::lock_guard<std::mutex> lock(mutex_);
    return controls_;
}

void RenderLoop::set(const Controls& c) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        controls_ = c;
        controls_.generation = ++generation_;
    }
    wake_.notify_all();
}

/// Pauses rendering (returns once the pass in flight is done) or resumes it: --bench measures
/// the same passes without the window between the window's phases.
void RenderLoop::pause(bool on) {
    std::unique_lock<std::mutex> lock(mutex_);
    paused_ = on;
    if (on)
        idle_.wait(lock, [&] { return !busy_; });
    else
        wake_.notify_all();
}

/// Asks for the depth under a film position; answered after the next pass (focusAnswer).
void RenderLoop::requestFocus(glm::vec2 film) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        focusRequest_ = film;
        hasFocusRequest_ = true;
    }
    wake_.notify_all();
}

/// True when no focus request waits and the controls are still those of generation `g` (a
/// pass of generation g shows the view as it now stands).
bool RenderLoop::settled(uint64_t g) {
    std::lock_guard<std::mutex> lock(mutex_);
    return !hasFocusRequest_ && controls_.generation == g;
}

bool RenderLoop::latest(Published& out, uint64_t& seen) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (published_.passes == seen) return false;
    seen = published_.passes;
    std::swap(out, published_); // the shown pass's buffers go back to the render thread for reuse
    published_.passes = seen;
    return true;
}

std::string RenderLoop::error() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
}

void RenderLoop::apply(const Controls& c) {
    // Light size changes the emitters' geometry and the sky its sun: rebuild; everything else
    // is applied in place.
    bool skyChanged = scene_.hasSky && (c.sky.sunDirection != applied_.sky.sunDirection ||
                                        c.sky.turbidity != applied_.sky.turbidity ||
                                        c.sky.pollution != applied_.sky.pollution);
    if ((c.lightSize != applied_.lightSize && c.lightSize >= 0.0f) || skyChanged) {
        Scene s = scene_;
        if (skyChanged) {
            s.sky = c.sky;
            applySky(s);
        }
        if (c.lightSize >= 0.0f)
            for (Light& l : s.lights)
                l.size = glm::vec2(c.lightSize);
        s.camera = c.camera;
        renderer_ = std::make_unique<Renderer>(std::move(s));
        renderer_->setFrame(c.frame);
    }
    if (c.frame != applied_.frame) renderer_->setFrame(c.frame);
    renderer_->camera() = c.camera;
    if (c.phongExp > 0.0f && c.phongExp != applied_.phongExp)
        for (Material& m : renderer_->materials())
            if (m.reflects()) m.glossExponent = c.phongExp;
    RenderSettings rs = opt_.render;
    rs.mode = c.naive ? RenderMode::Naive : RenderMode::Packet;
    rs.volumes = c.volumes;
    rs.sampler = c.sampler;
    rs.tiling = c.tiling;
    int target = opt_.stillSpp();
    if (opt_.frames > 0 && opt_.accumulate == 0) target = opt_.frames * c.perFrame;
    progressive_ = std::make_unique<Progressive>(rs, c.perFrame, std::max(target, c.perFrame));
    applied_ = c;
}

void RenderLoop::run() {
    try {
        for (;;) {
            Controls c;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                // Sleep while the view has converged and nothing changed (--bench: never converged).
                wake_.wait(lock, [&] {
                    return quit_ ||
                           (!paused_ && (controls_.generation != applied_.generation || !progressive_ ||
                                         !progressive_->finished() || opt_.bench || hasFocusRequest_));
                });
                if (quit_) return;
                c = controls_;
                busy_ = true;
            }
            struct Idle { // marks the loop idle again however this turn ends
                RenderLoop& loop;
                ~Idle() {
                    std::lock_guard<std::mutex> lock(loop.mutex_);
                    loop.busy_ = false;
                    loop.idle_.notify_all();
                }
            } idle{*this};
            if (!progressive_ || c.generation != applied_.generation) apply(c);
            bool focus;
            glm::vec2 film;
            {
                std::lock_guard<std::mutex> lock(mutex_);
                focus = hasFocusRequest_;
                film = focusRequest_;
            }
            if (focus) {
                float depth = renderer_->depthAt(film, opt_.render.width, opt_.render.height);
                std::lock_guard<std::mutex> lock(mutex_);
                // The request is served together with the new focus: until then settled() is false
                // (a --frames run checking between the two saw the old focus as settled).
                hasFocusRequest_ = false;
                focusDepth_ = depth;
                if (depth > 0.0f) {
                    controls_.camera.focusDistance = depth;
                    controls_.generation = ++generation_;
                    std::printf("drt-view: focus distance %.6g (pixel %.0f,%.0f)\n", double(depth),
                                double(film.x), double(film.y));
                    std::fflush(stdout);
                }
                continue;
            }
            // --bench keeps rendering: a converged view starts again, as a user's moving view does
            // (so the passes stay within the sampler's tables, as they do for a user).
            if (progressive_->finished() && opt_.bench) progressive_->restart();
            if (progressive_->finished()) continue;
            RenderStats st;
            auto t0 = Clock::now();
            // The mean and its display image go straight into the recycled buffers published next
            // (written on the render threads as each tile ends: no copy, no allocation per pass, and
            // no pass over the image on the window thread).
            next_.exposure = exposure_.load(std::memory_order_relaxed);
            progressive_->pass(*renderer_, next_.image, next_.rgba, windowDisplay(next_.exposure), &st);
            double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
            next_.samples = progressive_->samples();
            next_.target = progressive_->target();
            next_.stats = st;
            next_.passSeconds = seconds;
            next_.generation = applied_.generation;
            next_.finishedAt = Clock::now();
            std::lock_guard<std::mutex> lock(mutex_);
            next_.passes = published_.passes + 1;
            std::swap(next_, published_);
            glfwPostEmptyEvent(); // wakes the window thread to show it
        }
    } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = e.what();
        published_.passes += 1;
    }
}

} // namespace drt::view
