#pragma once
#include <vector>

#include "renderer/film/image.h"
#include "renderer/integrator/settings.h"
#include "renderer/integrator/stats.h"

namespace drt {

class Renderer;

/// Progressive rendering: passes of `perPass` samples of a sampler made for `target` samples per
/// pixel, accumulated, so that after target / perPass passes the image is the render at `target`
/// spp (up to float summation order). restart() begins again (after any change of the view).
class Progressive {
  public:
    Progressive(RenderSettings settings, int perPass, int target);
    void restart() { done_ = 0; }
    /// Renders the next pass and writes the mean of the samples so far into `mean` (resized to the
    /// render; every pixel written, so a recycled buffer will do); false (and nothing done) once
    /// the target is reached.
    bool pass(const Renderer& renderer, Image& mean, RenderStats* stats = nullptr);
    /// The same pass, and the mean through `display` into `rgba` (resized; toRgba8's bytes).
    bool pass(const Renderer& renderer, Image& mean, std::vector<unsigned char>& rgba, const Display& display,
              RenderStats* stats = nullptr);
    int samples() const { return done_; }
    int target() const { return target_; }
    bool finished() const { return done_ >= target_; }
    RenderSettings& settings() { return rs_; }

  private:
    bool pass(const Renderer& renderer, Image& mean, unsigned char* rgba, const Display& display,
              RenderStats* stats);
    RenderSettings rs_;
    int perPass_, target_, done_ = 0;
    Image sum_;
};

} // namespace drt
