#include "renderer/film/film.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sampling/fastmath.h"

namespace drt {

TileFilm::TileFilm(int x0, int y0, int x1, int y1, int block, int count, bool aovs,
                   std::vector<glm::ivec2>& pixels, std::vector<glm::vec3>& sums)
    : count_(count), pix_(pixels), sum_(sums) {
    pix_.clear();
    for (int by = y0; by < y1; by += block)
        for (int bx = x0; bx < x1; bx += block)
            for (int y = by; y < std::min(by + block, y1); ++y)
                for (int x = bx; x < std::min(bx + block, x1); ++x)
                    pix_.push_back({x, y});
    sum_.assign(pix_.size(), glm::vec3(0.0f));
    if (aovs) aovSum_.assign(pix_.size(), glm::vec4(0.0f));
}

uint64_t TileFilm::addWave(uint64_t begin, std::vector<glm::vec3>& radiance,
                           const std::vector<glm::vec4>& aovSlots) {
    const int waveSize = int(radiance.size());
    const bool aovs = !aovSum_.empty();
    size_t sumPixel = size_t(begin / uint64_t(count_));
    int sumSample = int(begin % uint64_t(count_));
    // No NaN or Inf reaches a pixel: such samples count as black (and in the report). Looked for
    // over the wave's floats first (a vectorised OR), sample by sample only if found.
    uint64_t nonfinite = 0;
    if (!allFinite(&radiance[0].x, 3 * size_t(waveSize)))
        for (glm::vec3& c : radiance)
            if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z))) {
                c = glm::vec3(0.0f);
                ++nonfinite;
            }
    // (The pixel's running sum in a register, stored when the pixel ends: adding into memory chained
    // every sample through a store and a load. The same additions in the same order.)
    glm::vec3 running = sum_[sumPixel];
    for (int i = 0; i < waveSize; ++i) {
        running += radiance[size_t(i)];
        if (aovs) aovSum_[sumPixel] += aovSlots[size_t(i)];
        if (++sumSample == count_) {
            sum_[sumPixel] = running;
            sumSample = 0;
            if (++sumPixel < sum_.size()) running = sum_[sumPixel];
        }
    }
    if (sumSample != 0) sum_[sumPixel] = running;
    return nonfinite;
}

void TileFilm::write(int width, Image* out, const Accumulation* acc, Aovs* aovs,
                     std::vector<unsigned char>& words) {
    // Box filter: the mean of the pixel's samples.
    for (size_t i = 0; i < pix_.size(); ++i) {
        glm::vec3 v = sum_[i] / float(count_);
        if (!acc) {
            out->at(pix_[i].x, pix_[i].y) = v;
            continue;
        }
        glm::vec3& s = acc->sum->at(pix_[i].x, pix_[i].y);
        s += v * acc->weight;
        sum_[i] = s * acc->scale; // the accumulated mean, kept for the display conversion
        acc->mean->at(pix_[i].x, pix_[i].y) = sum_[i];
    }
    if (acc && acc->rgba) {
        // The tile's means through the display transform, then each pixel's word to its place.
        words.resize(4 * pix_.size());
        toRgba8(sum_.data(), sum_.size(), acc->display, words.data());
        for (size_t i = 0; i < pix_.size(); ++i)
            std::memcpy(acc->rgba + 4 * (size_t(pix_[i].y) * size_t(width) + size_t(pix_[i].x)),
                        &words[4 * i], 4);
    }
    if (aovs)
        for (size_t i = 0; i < pix_.size(); ++i) {
            glm::vec4 a = aovSum_[i] / float(count_);
            aovs->depth.at(pix_[i].x, pix_[i].y) = glm::vec3(a.w);
            aovs->normal.at(pix_[i].x, pix_[i].y) = glm::vec3(a);
        }
}

} // namespace drt
