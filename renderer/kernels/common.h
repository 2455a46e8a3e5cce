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

/// Lays records of 4-byte words out word by word, word w of record r at table[w][r], for the
/// packet loops' permutes (ShadeMaterialLanes, LightSelection::table).
template <class Record, class Word, int Words, int Columns>
void layOutByWord(const std::vector<Record>& records, Word (&table)[Words][Columns]) {
    static_assert(sizeof(Record) == Words * sizeof(Word), "a record is its words");
    assert(records.size() <= size_t(Columns));
    for (size_t r = 0; r < records.size(); ++r) {
        Word w[Words];
        std::memcpy(w, &records[r], sizeof(w));
        for (int k = 0; k < Words; ++k)
            table[k][r] = w[k];
    }
}

} // namespace drt
