#include "renderer/progressive.h"

#include <algorithm>

#include "renderer/renderer.h"

namespace drt {

Progressive::Progressive(RenderSettings settings, int perPass, int target)
    : rs_(std::move(settings)), perPass_(std::max(1, perPass)),
      target_(std::max(target, std::max(1, perPass))) {
    target_ -= target_ % perPass_; // whole passes
    rs_.spp = target_;
}

bool Progressive::pass(const Renderer& renderer, Image& mean, RenderStats* stats) {
    return pass(renderer, mean, nullptr, Display{}, stats);
}

bool Progressive::pass(const Renderer& renderer, Image& mean, std::vector<unsigned char>& rgba,
                       const Display& display, RenderStats* stats) {
    rgba.resize(size_t(rs_.width) * size_t(rs_.height) * 4);
    return pass(renderer, mean, rgba.data(), display, stats);
}

bool Progressive::pass(const Renderer& renderer, Image& mean, unsigned char* rgba, const Display& display,
                       RenderStats* stats) {
    if (finished()) return false;
    if (done_ == 0 || sum_.width != rs_.width || sum_.height != rs_.height) {
        sum_ = Image(rs_.width, rs_.height);
        done_ = 0;
    }
    if (mean.width != rs_.width || mean.height != rs_.height) mean = Image(rs_.width, rs_.height);
    rs_.spp = target_;
    rs_.firstSample = done_;
    rs_.sampleCount = perPass_;
    // Accumulated on the render threads as each tile ends (a serial pass over the image was a few
    // percent of a 1-spp frame, a parallel one still ~2%); each pixel's arithmetic is the same
    // whichever thread does it.
    renderer.renderInto(
        rs_, Accumulation{&sum_, &mean, float(perPass_), 1.0f / float(done_ + perPass_), rgba, display},
        stats);
    done_ += perPass_;
    return true;
}

} // namespace drt
