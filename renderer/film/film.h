#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/film/image.h"

namespace drt {

/// Arbitrary output variables of a render, box-filtered over each pixel's samples like the image:
/// the camera ray's hit distance (0 where it misses) and the unit geometric normal facing the camera
/// (zero where it misses).
struct Aovs {
    Image depth, normal;
};

/// Where a render's pixels go instead of a returned image (progressive accumulation, on the render
/// threads as each tile ends): `*sum` += pixel * weight, then `*mean` = `*sum` * scale. Both are
/// sized like the render; every tile is rendered (tileStride 1). With `rgba` (4 bytes per pixel,
/// rows as the image's), the mean through `display` goes there too, as toRgba8 makes it: the
/// window's texture, converted while the tile's pixels are in cache.
struct Accumulation {
    Image* sum = nullptr;
    Image* mean = nullptr;
    float weight = 1.0f, scale = 1.0f;
    unsigned char* rgba = nullptr;
    Display display{};
};

/// One tile of the film: its pixels in block order, each pixel's samples summed in sample order as
/// waves of radiance arrive, and at the tile's end the reconstruction filter's value written where
/// the render's pixels go. The filter is the box over the pixel (every sample weighs 1 in its own
/// pixel): the same sums in the same order for any thread count.
class TileFilm {
  public:
    /// The tile [x0, x1) x [y0, y1) in blocks of block x block pixels (each block's pixels row by
    /// row, blocks row by row), `count` samples a pixel, `aovs`: sum the camera rays' AOVs too.
    /// The pixel and sum buffers are the caller's (a render thread's, kept across tiles).
    TileFilm(int x0, int y0, int x1, int y1, int block, int count, bool aovs, std::vector<glm::ivec2>& pixels,
             std::vector<glm::vec3>& sums);
    const std::vector<glm::ivec2>& pixels() const { return pix_; }
    /// The (pixel, sample) pairs of the tile.
    uint64_t samples() const { return uint64_t(pix_.size()) * uint64_t(count_); }
    /// Adds the radiance of pairs [begin, begin + radiance.size()) (and their AOV slots). NaN or Inf
    /// samples count as black: returns how many there were.
    uint64_t addWave(uint64_t begin, std::vector<glm::vec3>& radiance,
                     const std::vector<glm::vec4>& aovSlots);
    /// The tile's pixels into `out` (or accumulated into `acc`, with its display words), and its
    /// AOVs into `aovs`; `words` is scratch for the display conversion.
    void write(int width, Image* out, const Accumulation* acc, Aovs* aovs, std::vector<unsigned char>& words);

  private:
    int count_;
    std::vector<glm::ivec2>& pix_;
    std::vector<glm::vec3>& sum_;
    std::vector<glm::vec4> aovSum_;
};

} // namespace drt
