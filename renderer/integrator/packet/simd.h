#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <immintrin.h>

/// The packet integrator's ISA-specific pieces, in one place: compress-append (queues), permutes
/// (material and light lookups), strided gathers (path states), interleaved adds (radiance runs) and
/// template stores (camera path states). Every function gives the same values on every ISA: the
/// AVX-512 and AVX2 bodies are the scalar loop's result in fewer instructions. Callers ask
/// kPermutes before taking a path that only pays with native permutes and gathers.
namespace drt::simd {

#if defined(__AVX512F__)
constexpr bool kPermutes = true; // 16-lane permutes, gathers and compresses are single instructions
#else
constexpr bool kPermutes = false;
#endif

/// For each 8-bit lane mask, the lanes it sets in order (then zeros): the permutation that moves
/// them to the front of an 8-lane vector (the AVX2 compress).
struct CompressTable {
    alignas(32) uint32_t index[256][8];
    constexpr CompressTable() : index{} {
        for (uint32_t m = 0; m < 256; ++m) {
            uint32_t k = 0;
            for (uint32_t i = 0; i < 8; ++i)
                if (m & (1u << i)) index[m][k++] = i;
        }
    }
};
[[maybe_unused]] constexpr CompressTable kCompress8{};

/// For each 8-bit lane mask, the byte shuffle that moves its set 16-bit lanes to the front of 8
/// (the AVX2 compress of sample slots; the rest of the bytes zero).
struct CompressTable16 {
    alignas(16) uint8_t byte[256][16];
    constexpr CompressTable16() : byte{} {
        for (uint32_t m = 0; m < 256; ++m) {
            uint32_t k = 0;
            for (uint32_t i = 0; i < 8; ++i)
                if (m & (1u << i)) byte[m][k++] = uint8_t(2 * i), byte[m][k++] = uint8_t(2 * i + 1);
            for (; k < 16; ++k)
                byte[m][k] = 0x80; // (pshufb: zero)
        }
    }
};
[[maybe_unused]] constexpr CompressTable16 kCompress16{};

/// Writes the lanes set in `lanes` of src[0..16) to dst in lane order. May write up to 16 floats
/// past dst (the caller leaves room); returns how many were appended.
inline size_t compressStore(float* dst, const float* src, uint32_t lanes) {
#if defined(__AVX512F__)
    _mm512_storeu_ps(dst, _mm512_maskz_compress_ps(__mmask16(lanes), _mm512_loadu_ps(src)));
#elif defined(__AVX2__)
    // No compress instruction: each half's lanes moved to its front by the permutation its 8-bit
    // mask looks up (stores past the last lane land in the room the caller left).
    const uint32_t lo = lanes & 0xffu, hi = (lanes >> 8) & 0xffu;
    const __m256i permLo = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress8.index[lo]));
    const __m256i permHi = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress8.index[hi]));
    _mm256_storeu_ps(dst, _mm256_permutevar8x32_ps(_mm256_loadu_ps(src), permLo));
    _mm256_storeu_ps(dst + __builtin_popcount(lo),
                     _mm256_permutevar8x32_ps(_mm256_loadu_ps(src + 8), permHi));
#else
    size_t k = 0;
    for (uint32_t m = lanes; m; m &= m - 1)
        dst[k++] = src[__builtin_ctz(m)];
#endif
    return size_t(__builtin_popcount(lanes));
}

/// compressStore for 16-bit words (sample slots); may write up to 16 words past dst.
inline void compressStore(uint16_t* dst, const uint16_t* src, uint32_t lanes) {
#if defined(__AVX512F__)
    // (the zero-masked conversions: GCC 12's unmasked ones warn of an undefined operand)
    __m512i s =
        _mm512_maskz_cvtepu16_epi32(0xffff, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src)));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(dst),
        _mm512_maskz_cvtepi32_epi16(0xffff, _mm512_maskz_compress_epi32(__mmask16(lanes), s)));
#elif defined(__AVX2__)
    // Each half's 8 words moved to its front by the byte shuffle its 8-bit mask looks up.
    const uint32_t lo = lanes & 0xffu, hi = (lanes >> 8) & 0xffu;
    const __m128i shufLo = _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress16.byte[lo]));
    const __m128i shufHi = _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress16.byte[hi]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst),
                     _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src)), shufLo));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + __builtin_popcount(lo)),
                     _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 8)), shufHi));
#else
    size_t k = 0;
    for (uint32_t m = lanes; m; m &= m - 1)
        dst[k++] = src[__builtin_ctz(m)];
#endif
}

/// dst[i] = column[index[i]] for 16 lanes from a column of `count` 4-byte words (readable up to the
/// next multiple of 16, and up to 32 when count <= 32): one permute across one (count <= 16) or two
/// (count <= 32) 16-word vectors, else a gather. Returns the mask of lanes whose word is non-zero.
inline uint32_t lookUp16(const uint32_t* column, size_t count, const uint32_t* index, uint32_t* dst) {
#if defined(__AVX512F__)
    const __m512i id = _mm512_loadu_si512(index);
    __m512i v;
    if (count <= 16) {
        v = _mm512_maskz_permutexvar_epi32(0xffff, id, _mm512_loadu_si512(column));
    } else if (count <= 32) {
        v = _mm512_maskz_permutex2var_epi32(0xffff, _mm512_loadu_si512(column), id,
                                            _mm512_loadu_si512(column + 16));
    } else {
        // (masked: GCC 12's unmasked gather warns of an undefined operand)
        v = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, id, column, 4);
    }
    _mm512_storeu_si512(dst, v);
    return uint32_t(_mm512_test_epi32_mask(v, v));
#else
    (void)count;
    uint32_t set = 0;
    for (int i = 0; i < 16; ++i)
        dst[i] = column[index[i]], set |= uint32_t(dst[i] != 0) << i;
    return set;
#endif
}

/// lookUp16 of floats (their bits: the same values).
inline void lookUp16(const float* column, size_t count, const uint32_t* index, float* dst) {
    lookUp16(reinterpret_cast<const uint32_t*>(column), count, index, reinterpret_cast<uint32_t*>(dst));
}

/// Word `word` of 16 records of `stride` 4-byte words each, from base (a strided gather): dst[i] =
/// the word at base + 4 (i stride + word), masked by `keep` (bitwise AND).
inline void gatherWords(const void* base, int stride, int word, uint32_t keep, uint32_t* dst) {
#if defined(__AVX512F__)
    const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    const __m512i at =
        _mm512_add_epi32(_mm512_mullo_epi32(lane, _mm512_set1_epi32(stride)), _mm512_set1_epi32(word));
    // (masked: GCC 12's unmasked gather warns of an undefined operand)
    const __m512i v = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff, at, base, 4);
    _mm512_store_si512(dst, _mm512_and_si512(v, _mm512_set1_epi32(int32_t(keep))));
#else
    const char* b = static_cast<const char*>(base);
    for (int i = 0; i < 16; ++i) {
        std::memcpy(&dst[i], b + 4 * (size_t(i) * size_t(stride) + size_t(word)), 4);
        dst[i] &= keep;
    }
#endif
}

/// Where the 48 floats of 16 consecutive vec3s come from in three SoA channels: for each 16-float
/// vector of the run, the lane of each float and which of its floats are green and blue.
struct Interleave3 {
    alignas(64) int32_t lane[3][16];
    uint16_t green[3], blue[3];
    constexpr Interleave3() : lane{}, green{}, blue{} {
        for (int v = 0; v < 3; ++v)
            for (int j = 0; j < 16; ++j) {
                int p = 16 * v + j;
                lane[v][j] = p / 3;
                if (p % 3 == 1) green[v] = uint16_t(green[v] | (1u << j));
                if (p % 3 == 2) blue[v] = uint16_t(blue[v] | (1u << j));
            }
    }
};
[[maybe_unused]] constexpr Interleave3 kInterleave3{};

/// Adds three SoA channels of 16 lanes (64-byte aligned) to 48 interleaved floats at dst (16
/// consecutive rgb triples): dst[3 i + c] += channel c's lane i.
inline void addInterleaved3(float* dst, const float* r, const float* g, const float* b) {
#if defined(__AVX512F__)
    const __m512 vr = _mm512_load_ps(r), vg = _mm512_load_ps(g), vb = _mm512_load_ps(b);
    for (int v = 0; v < 3; ++v) {
        const __m512i lane = _mm512_load_si512(kInterleave3.lane[v]);
        __m512 x = _mm512_maskz_permutexvar_ps(0xffff, lane, vr); // (zero-masked: see compressStore)
        x = _mm512_mask_permutexvar_ps(x, __mmask16(kInterleave3.green[v]), lane, vg);
        x = _mm512_mask_permutexvar_ps(x, __mmask16(kInterleave3.blue[v]), lane, vb);
        _mm512_storeu_ps(dst + 16 * v, _mm512_add_ps(_mm512_loadu_ps(dst + 16 * v), x));
    }
#else
    for (int i = 0; i < 16; ++i)
        dst[3 * i] += r[i], dst[3 * i + 1] += g[i], dst[3 * i + 2] += b[i];
#endif
}

/// A run of 16 records of Words 4-byte words each, as 16-word vectors: the template's words, with
/// three fields substituted per record (a counter added to one, two values broadcast into two).
template <int Words> struct WordRun {
    alignas(64) int32_t word[Words][16];       // the 16 * Words words of the run, 16 per vector
    uint16_t count[Words], a[Words], b[Words]; // per vector: the words that take the counter, a and b
};

/// Writes 16 records of a WordRun: word w of the run is the template's, plus `first` where it is a
/// counter word (record k gets first + its template value), `a` or `b` where it is one of those.
template <int Words>
inline void storeWordRun(void* out, const WordRun<Words>& run, int32_t first, int32_t a, int32_t b) {
#if defined(__AVX512F__)
    const __m512i vf = _mm512_set1_epi32(first), va = _mm512_set1_epi32(a), vb = _mm512_set1_epi32(b);
    char* o = static_cast<char*>(out);
    for (int v = 0; v < Words; ++v) {
        __m512i w = _mm512_load_si512(run.word[v]);
        w = _mm512_mask_add_epi32(w, __mmask16(run.count[v]), w, vf);
        w = _mm512_mask_mov_epi32(w, __mmask16(run.a[v]), va);
        w = _mm512_mask_mov_epi32(w, __mmask16(run.b[v]), vb);
        _mm512_storeu_si512(o + 64 * v, w);
    }
#else
    int32_t* o = static_cast<int32_t*>(out);
    for (int v = 0; v < Words; ++v)
        for (int j = 0; j < 16; ++j) {
            int32_t w = run.word[v][j];
            if (run.count[v] >> j & 1) w += first;
            if (run.a[v] >> j & 1) w = a;
            if (run.b[v] >> j & 1) w = b;
            o[16 * v + j] = w;
        }
#endif
}

#if defined(__AVX2__)
/// The 4x4 transpose of words in each 128-bit half of a, b, c, d (its own inverse).
inline void transposeHalves4x4(__m256& a, __m256& b, __m256& c, __m256& d) {
    const __m256 t0 = _mm256_unpacklo_ps(a, b), t1 = _mm256_unpackhi_ps(a, b);
    const __m256 t2 = _mm256_unpacklo_ps(c, d), t3 = _mm256_unpackhi_ps(c, d);
    a = _mm256_shuffle_ps(t0, t2, 0x44), b = _mm256_shuffle_ps(t0, t2, 0xee);
    c = _mm256_shuffle_ps(t1, t3, 0x44), d = _mm256_shuffle_ps(t1, t3, 0xee);
}
#endif

/// 16 lanes of 12 word fields (field[f][lane]) as 16 records of 12 words (record[12 lane + f]).
inline void fieldsToRecords(const float* const (&field)[12], float* record) {
#if defined(__AVX2__)
    // Per 8 lanes and 4 fields: a transpose per half, lane k's 4 words in half 0 of vector k, lane
    // k + 4's in half 1.
    for (int base = 0; base < 16; base += 8)
        for (int q = 0; q < 12; q += 4) {
            __m256 v[4];
            for (int f = 0; f < 4; ++f)
                v[f] = _mm256_loadu_ps(field[q + f] + base);
            transposeHalves4x4(v[0], v[1], v[2], v[3]);
            for (int k = 0; k < 4; ++k) {
                _mm_storeu_ps(record + 12 * (base + k) + q, _mm256_castps256_ps128(v[k]));
                _mm_storeu_ps(record + 12 * (base + k + 4) + q, _mm256_extractf128_ps(v[k], 1));
            }
        }
#else
    for (int i = 0; i < 16; ++i)
        for (int f = 0; f < 12; ++f)
            record[12 * i + f] = field[f][i];
#endif
}

/// The reverse of fieldsToRecords: 16 records of 12 words into 12 fields of 16 lanes.
inline void recordsToFields(const float* record, float* const (&field)[12]) {
#if defined(__AVX2__)
    for (int base = 0; base < 16; base += 8)
        for (int q = 0; q < 12; q += 4) {
            __m256 v[4];
            for (int k = 0; k < 4; ++k)
                v[k] = _mm256_set_m128(_mm_loadu_ps(record + 12 * (base + k + 4) + q),
                                       _mm_loadu_ps(record + 12 * (base + k) + q));
            transposeHalves4x4(v[0], v[1], v[2], v[3]);
            for (int f = 0; f < 4; ++f)
                _mm256_storeu_ps(field[q + f] + base, v[f]);
        }
#else
    for (int i = 0; i < 16; ++i)
        for (int f = 0; f < 12; ++f)
            field[f][i] = record[12 * i + f];
#endif
}

} // namespace drt::simd
