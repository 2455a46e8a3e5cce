#include "registry.h"

#include "common/error.h"
#include "pattern_sampler.h"
#include "zsobol.h"

namespace drt {

const std::vector<SamplerInfo>& samplerRegistry() {
    static const std::vector<SamplerInfo> registry = {
        {"uncoop-hammersley", true,
         "pattern k: one 4x4 cell of a 256-point Hammersley set, rescaled (not cooperative)"},
        {"jittered", true, "16 independently jittered 4x4 grids"},
        {"indep-sudoku", true, "16 sudoku patterns, each from a solution of its own (not cooperative)"},
        {"coop-sudoku", true,
         "the 16 digits of one sudoku solution: together a 16x16 grid (cell centres; light and gloss values "
         "jittered in their cells) (default)"},
        {"coop-latin-sudoku", true,
         "coop-sudoku perturbed in its cells so the merged 256 points form a Latin square"},
        {"coop-hammersley", true,
         "pattern k: the k-th point of every cell of a 256-point Hammersley set (cooperative)"},
        {"random-patterns", true, "16 patterns of uniform random points"},
        {"owen-sobol", true, "16 cooperating (0,4,2)-nets of one Owen-scrambled (0,8,2)-net"},
        {"zsobol", false,
         "Owen-scrambled Sobol nets per pixel, pixels in Morton order with shuffled digits (blue-noise "
         "error)"},
        {"random", false, "independent uniform values per pixel (baseline)"},
        {"jittered-pixel", false, "a jittered grid per pixel, strata shuffled per pixel (baseline)"},
    };
    return registry;
}

std::vector<std::string> samplerNames() {
    std::vector<std::string> names;
    for (const SamplerInfo& s : samplerRegistry())
        names.push_back(s.name);
    return names;
}

const SamplerInfo& findSampler(const std::string& name) {
    for (const SamplerInfo& s : samplerRegistry())
        if (s.name == name) return s;
    std::string known;
    for (const SamplerInfo& s : samplerRegistry())
        known += (known.empty() ? "" : ", ") + s.name;
    throw Error("--sampler", "unknown sampler \"" + name + "\" (known: " + known + ")");
}

std::unique_ptr<Sampler> makeSampler(const std::string& name, uint32_t spp, Tiling tiling, uint32_t seed) {
    const SamplerInfo& info = findSampler(name);
    if (info.name == "random") return std::make_unique<RandomSampler>(spp, seed);
    if (info.name == "jittered-pixel") return std::make_unique<JitteredSampler>(spp, seed);
    if (info.name == "zsobol") return std::make_unique<ZSobolSampler>(spp, seed);
    return std::make_unique<PatternSampler>(info.name, tiling, spp, seed);
}

std::unique_ptr<Sampler> makeSampler(const std::string& name, int spp, const std::string& tiling,
                                     uint32_t seed) {
    return makeSampler(name, uint32_t(spp), parseTiling(tiling), seed);
}

} // namespace drt
