#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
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

TEST(Simd, FieldsBecomeRecordsAndBack) {
    // 12 fields of 16 lanes, every word distinct (denormal bit patterns too: the transposes move
    // bits, never values): record[12 lane + field] is field[field][lane], and the reverse restores
    // every field.
    alignas(64) float in[12][16], back[12][16] = {};
    for (int f = 0; f < 12; ++f)
        for (int i = 0; i < 16; ++i)
            in[f][i] = f == 11 ? std::bit_cast<float>(uint32_t(7 * i + 1)) : float(100 * f + i) + 0.25f;
    const float* const fields[12] = {in[0], in[1], in[2], in[3], in[4],  in[5],
                                     in[6], in[7], in[8], in[9], in[10], in[11]};
    alignas(64) float record[12 * 16];
    drt::simd::fieldsToRecords(fields, record);
    int wrong = 0;
    for (int i = 0; i < 16; ++i)
        for (int f = 0; f < 12; ++f)
            wrong += std::bit_cast<uint32_t>(record[12 * i + f]) != std::bit_cast<uint32_t>(in[f][i]);
    EXPECT_EQ(wrong, 0);
    float* const out[12] = {back[0], back[1], back[2], back[3], back[4],  back[5],
                            back[6], back[7], back[8], back[9], back[10], back[11]};
    drt::simd::recordsToFields(record, out);
    EXPECT_EQ(std::memcmp(in, back, sizeof(in)), 0);
}
