#pragma once
#include <algorithm>
#include <cassert>
#include <cstring>
#include <vector>

#include <glm/glm.hpp>

namespace drt {

/// Throughput below which a path is dropped (its contribution is lost in the film's round-off).
constexpr float kMinWeight = 1e-5f;

inline float maxComponent(glm::vec3 v) {
    return std::max(v.x, std::max(v.y, v.z));
}

inline glm::vec3 lerpPoint(glm::vec3 a, glm::vec3 b, float t) {
    return a * (1.0f - t) + b * t;
}

/// A colour as three lane values (kernels return it by value: it stays in registers).
struct Rgb {
    float r, g, b;
};

/// A reflection's throughput for Russian roulette: its largest channel (std::max's expression,
/// written on values: on array elements GCC made std::max's references a gather).
inline float throughput(float r, float g, float b) {
    float m = g < b ? b : g;
    return r < m ? m : r;
}

/// Power-heuristic weight of the strategy with density a against the one with density b.
__attribute__((always_inline)) inline float powerHeuristic(float a, float b) {
    float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

/// Lays records of 4-byte words out as columns, word w of record r at columns[w * stride + r] (each
/// column `stride` words, zero past the records), for the packet loops' permutes and gathers
/// (ShadeMaterialLanes, LightSelection::columns).
template <class Word, class Record>
std::vector<Word> layOutAsColumns(const std::vector<Record>& records, size_t stride) {
    constexpr size_t kWords = sizeof(Record) / sizeof(Word);
    static_assert(sizeof(Record) == kWords * sizeof(Word), "a record is its words");
    assert(records.size() <= stride);
    std::vector<Word> columns(kWords * stride, Word(0));
    for (size_t r = 0; r < records.size(); ++r) {
        Word w[kWords];
        std::memcpy(w, &records[r], sizeof(w));
        for (size_t k = 0; k < kWords; ++k)
            columns[k * stride + r] = w[k];
    }
    return columns;
}

} // namespace drt
