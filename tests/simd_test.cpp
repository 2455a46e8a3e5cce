#include <algorithm>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/integrator/packet/simd.h"

namespace {

/// The lanes set in `lanes` of src[0..16), in lane order: what every compressStore must write.
template <class T> std::vector<T> setLanes(const T* src, uint32_t lanes) {
    std::vector<T> v;
    for (int i = 0; i < 16; ++i)
        if (lanes & (1u << i)) v.push_back(src[i]);
    return v;
}

} // namespace

TEST(Simd, CompressStoreOfFloatsKeepsTheSetLanesInOrder) {
    // Every one of the 65,536 lane masks, on distinct values, into a buffer with room for the
    // stores past the last lane: the first popcount(mask) words are the set lanes in order.
    alignas(64) float src[16];
    for (int i = 0; i < 16; ++i)
        src[i] = 1.5f + float(i);
    int wrong = 0;
    for (uint32_t lanes = 0; lanes < 65536u; ++lanes) {
        float dst[32];
        size_t k = drt::simd::compressStore(dst, src, lanes);
        std::vector<float> want = setLanes(src, lanes);
        wrong += k != want.size() || !std::equal(want.begin(), want.end(), dst);
    }
    EXPECT_EQ(wrong, 0);
}

TEST(Simd, CompressStoreOfSlotsKeepsTheSetLanesInOrder) {
    // The same for 16-bit sample slots (values above 255 too: both bytes of a word move).
    alignas(64) uint16_t src[16];
    for (int i = 0; i < 16; ++i)
        src[i] = uint16_t(40000 + 257 * i);
    int wrong = 0;
    for (uint32_t lanes = 0; lanes < 65536u; ++lanes) {
        uint16_t dst[32];
        drt::simd::compressStore(dst, src, lanes);
        std::vector<uint16_t> want = setLanes(src, lanes);
        wrong += !std::equal(want.begin(), want.end(), dst);
    }
    EXPECT_EQ(wrong, 0);
}
