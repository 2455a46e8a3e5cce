#pragma once
#include <memory>
#include <string>
#include <vector>

#include "patterns.h"
#include "sampler.h"

namespace drt {

/// A sampler the command line can name: its name, whether a tiling lays its patterns on pixels,
/// and a one-line description.
struct SamplerInfo {
    std::string name;
    bool tiled;
    std::string description;
};

/// Every sampler, in the order `--list-samplers` prints them: the pattern strategies of the
/// paper's section 4.2 (tiled), then the per-pixel baselines. The one place names are known.
const std::vector<SamplerInfo>& samplerRegistry();
/// The names of samplerRegistry(), in order.
std::vector<std::string> samplerNames();
/// The entry named `name`; throws drt::Error("--sampler", ...) listing the known names otherwise.
const SamplerInfo& findSampler(const std::string& name);
/// Makes the sampler `name` for `spp` samples per pixel (`tiling` is used by tiled samplers only).
/// The sampler seed of reference renders (drt-error, drt-stats, the error tests): a stream that shares
/// no value with the default one (0) of the renders they judge.
constexpr uint32_t kReferenceSeed = 0x5eed1u;

/// `seed` changes every value the sampler gives (0: the default stream): a reference render judged
/// against another must not share its samples, or the error it reports is too low.
std::unique_ptr<Sampler> makeSampler(const std::string& name, uint32_t spp, Tiling tiling = Tiling::Sudoku16,
                                     uint32_t seed = 0);
/// makeSampler with the tiling by name ("regular4" or "sudoku16"); throws drt::Error for a bad one.
std::unique_ptr<Sampler> makeSampler(const std::string& name, int spp, const std::string& tiling,
                                     uint32_t seed = 0);

} // namespace drt
