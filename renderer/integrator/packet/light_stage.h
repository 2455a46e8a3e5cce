#pragma once
#include <cstdint>
#include <cstring>

#include "renderer/integrator/packet/simd.h"
#include "renderer/integrator/shading.h"
#include "renderer/kernels/environment_light.h"
#include "renderer/kernels/light.h"

/// The packet shade stage's direct lighting (paper 3.2): lightLane over a packet's lanes, each lit
/// by the light it chose, with the lights' parameters broadcast, selected, permuted or gathered.
namespace drt {

/// The SoA inputs of lightLane for a packet (16 lanes each).
struct LanesIn {
    const float *px, *py, *pz, *off, *nx, *ny, *nz, *gx, *gy, *gz, *dx, *dy, *dz, *wR, *wG, *wB, *kdR, *kdG,
        *kdB, *ksR, *ksG, *ksB, *phongN, *rfR, *rfG, *rfB, *glossN, *lu, *lv;
};

/// lightLane over lanes [0, n), lane i lit by entryOf(i), into the packet's shadow rays (SoA
/// stores: the loop vectorises, the output aliases none of the inputs).
template <bool Spec, bool Gloss, bool Rects, class EntryOf>
__attribute__((always_inline)) inline void lightPass(const LanesIn& in, int n, PacketShade& __restrict o,
                                                     EntryOf entryOf) {
    for (int i = 0; i < n; ++i) {
        LightLane l = lightLane<Spec, Gloss, Rects>(
            in.px[i], in.py[i], in.pz[i], in.off[i], in.nx[i], in.ny[i], in.nz[i], in.gx[i], in.gy[i],
            in.gz[i], in.dx[i], in.dy[i], in.dz[i], in.wR[i], in.wG[i], in.wB[i], in.kdR[i], in.kdG[i],
            in.kdB[i], in.ksR[i], in.ksG[i], in.ksB[i], in.phongN[i], in.rfR[i], in.rfG[i], in.rfB[i],
            in.glossN[i], entryOf(i), in.lu[i], in.lv[i]);
        o.sox[i] = l.ox;
        o.soy[i] = l.oy;
        o.soz[i] = l.oz;
        o.sdx[i] = l.dx;
        o.sdy[i] = l.dy;
        o.sdz[i] = l.dz;
        o.stf[i] = l.tfar;
        o.scr[i] = l.r;
        o.scg[i] = l.g;
        o.scb[i] = l.b;
        o.shadow[i] = l.ok;
    }
}

/// Calls pass(entryOf) with entryOf(i) the entry of lane i's light: the light's parameters broadcast
/// when every lane chose the same one, permuted from the lights' columns (AVX-512, up to 16 lights),
/// selected between two lights, or gathered per lane otherwise (a pass loops over the lanes calling
/// it: inlined, each variant its own vectorised loop).
template <class Pass>
__attribute__((always_inline)) inline void withLaneLights(const LightSelection& L, const uint32_t* light,
                                                          int n, Pass&& pass) {
    // The lanes' lowest and highest light (min/max reductions: vectorised loops, from lane 0 so that
    // 16 lanes make one vector, by selects on values: std::min's references did not vectorise); two
    // lights when every lane has one of those two.
    uint32_t lo = light[0], hi = light[0];
    for (int i = 0; i < n; ++i) {
        uint32_t l = light[i];
        lo = l < lo ? l : lo;
        hi = l > hi ? l : hi;
    }
    if (lo == hi) {
        const LightSelection::Entry e = L.lights[lo];
        auto same = [&](int) -> const LightSelection::Entry& { return e; };
        return pass(same);
    }
    if (simd::kPermutes && !L.columns.empty()) {
        // Each lane's light parameters by one permute (up to 32 lights) or gather (more) per field
        // from the lights' columns (the same values as reading the entries), in SoA for the pass.
        LightSelection::Columns lanes;
        for (int w = 0; w < LightSelection::kEntryWords; ++w)
            simd::lookUp16(L.column(w), L.lights.size(), light, lanes.field(w));
        return pass([&](int i) { return lanes.at(i); });
    }
    // Two lights among the lanes (two-light scenes: most mixed packets): each parameter a select
    // between the two lights' (the same values as gathering them: the same bits).
    uint32_t other = light[0] == lo ? hi : lo; // the light other than lane 0's
    uint32_t third = 0;
    for (int i = 0; i < n; ++i)
        third |= uint32_t((light[i] != lo) & (light[i] != hi));
    bool two = third == 0;
    if (two) {
        const LightSelection::Entry a = L.lights[light[0]], b = L.lights[other];
        alignas(64) int32_t isB[kPacketSize];
        for (int i = 0; i < n; ++i)
            isB[i] = light[i] != light[0];
        return pass([&](int i) {
            bool s = isB[i] != 0;
            LightSelection::Entry e;
            e.cx = s ? b.cx : a.cx;
            e.cy = s ? b.cy : a.cy;
            e.cz = s ? b.cz : a.cz;
            e.ux = s ? b.ux : a.ux;
            e.uy = s ? b.uy : a.uy;
            e.uz = s ? b.uz : a.uz;
            e.vx = s ? b.vx : a.vx;
            e.vy = s ? b.vy : a.vy;
            e.vz = s ? b.vz : a.vz;
            e.nx = s ? b.nx : a.nx;
            e.ny = s ? b.ny : a.ny;
            e.nz = s ? b.nz : a.nz;
            e.ir = s ? b.ir : a.ir;
            e.ig = s ? b.ig : a.ig;
            e.ib = s ? b.ib : a.ib;
            e.pdf = s ? b.pdf : a.pdf;
            e.misArea = s ? b.misArea : a.misArea;
            e.distant = s ? b.distant : a.distant;
            e.lambert = s ? b.lambert : a.lambert;
            e.spotScale = s ? b.spotScale : a.spotScale;
            e.spotOffset = s ? b.spotOffset : a.spotOffset;
            e.versMax = s ? b.versMax : a.versMax;
            return e;
        });
    }
    alignas(64) uint32_t lanes[kPacketSize];
    std::memcpy(lanes, light, sizeof(uint32_t) * size_t(n));
    const LightSelection::Entry* entries = L.lights.data();
    auto own = [&](int i) -> const LightSelection::Entry& { return entries[lanes[i]]; };
    pass(own);
}

/// lightLane over a packet's lanes, each with the light it chose (withLaneLights).
template <bool Spec, bool Gloss, bool Rects>
void lightLanes(const LightSelection& L, const uint32_t* light, int n, const LanesIn& in, PacketShade& ll) {
    withLaneLights(
        L, light, n, [&](auto entryOf) __attribute__((always_inline)) {
            lightPass<Spec, Gloss, Rects>(in, n, ll, entryOf);
        });
}

/// A packet's light choices: each lane's light-sample values (Dim::Light), its light chosen by power
/// (Dim::LightChoice; the environment, when it lights, is the choice after the lamps), the lanes
/// that chose the environment, and the lamp each lane's lamp pass reads (the environment's lanes
/// take the last lamp there, then are overwritten).
struct LaneLightChoices {
    alignas(64) float lu[kPacketSize], lv[kPacketSize];
    alignas(64) uint32_t light[kPacketSize] = {}, lamp[kPacketSize] = {}; // (every lane: lookups read 16)
    uint32_t environment = 0;
};

inline void chooseLaneLights(const ShadingContext& ctx, const SampleLanes& keys, int n, LaneLightChoices& c) {
    const LightSelection& S = ctx.lightSelection;
    ctx.sampler.get2DLanes(keys, Dim::Light, c.lu, c.lv);
    if (S.choices() > 1) {
        float choice[kPacketSize];
        ctx.sampler.get1DLanes(keys, Dim::LightChoice, choice);
        pickLights(S, choice, n, c.light);
    }
    uint32_t last = S.lights.empty() ? 0u : uint32_t(S.lights.size() - 1);
    for (int i = 0; i < n; ++i) {
        c.environment |= uint32_t(S.environment && c.light[i] == S.environmentChoice) << i;
        c.lamp[i] = c.light[i] < last ? c.light[i] : last;
    }
}

/// Lane i's environment sample (environmentLane) into its shadow ray.
inline void lightEnvironmentLane(const LightSelection& S, const LanesIn& in, int i, PacketShade& o) {
    LightLane l =
        environmentLane(*S.environment, in.px[i], in.py[i], in.pz[i], in.off[i], in.nx[i], in.ny[i], in.nz[i],
                        in.gx[i], in.gy[i], in.gz[i], in.dx[i], in.dy[i], in.dz[i],
                        {in.wR[i], in.wG[i], in.wB[i]}, {in.kdR[i], in.kdG[i], in.kdB[i]},
                        {in.ksR[i], in.ksG[i], in.ksB[i]}, in.phongN[i], {in.rfR[i], in.rfG[i], in.rfB[i]},
                        S.environmentPdf, in.lu[i], in.lv[i], S.environment->lobeFraction());
    o.sox[i] = l.ox;
    o.soy[i] = l.oy;
    o.soz[i] = l.oz;
    o.sdx[i] = l.dx;
    o.sdy[i] = l.dy;
    o.sdz[i] = l.dz;
    o.stf[i] = l.tfar;
    o.scr[i] = l.r;
    o.scg[i] = l.g;
    o.scb[i] = l.b;
    o.shadow[i] = l.ok;
}

/// constantEnvironmentLane over all lanes (vectorised: SoA stores), kept for the lanes in `lanes`.
inline void lightConstantEnvironmentLanes(const LightSelection& S, const LanesIn& in, int n, uint32_t lanes,
                                          PacketShade& o) {
    alignas(64) float ox[kPacketSize], oy[kPacketSize], oz[kPacketSize], dx[kPacketSize], dy[kPacketSize],
        dz[kPacketSize], r[kPacketSize], g[kPacketSize], b[kPacketSize];
    alignas(64) int32_t ok[kPacketSize];
    const glm::vec3 c = S.environment->color();
    const float choice = S.environmentPdf;
    for (int i = 0; i < n; ++i) {
        LightLane l = constantEnvironmentLane(
            c.x, c.y, c.z, in.px[i], in.py[i], in.pz[i], in.off[i], in.nx[i], in.ny[i], in.nz[i], in.gx[i],
            in.gy[i], in.gz[i], in.dx[i], in.dy[i], in.dz[i], in.wR[i], in.wG[i], in.wB[i], in.kdR[i],
            in.kdG[i], in.kdB[i], in.ksR[i], in.ksG[i], in.ksB[i], in.phongN[i], in.rfR[i], in.rfG[i],
            in.rfB[i], choice, in.lu[i], in.lv[i]);
        ox[i] = l.ox, oy[i] = l.oy, oz[i] = l.oz, dx[i] = l.dx, dy[i] = l.dy, dz[i] = l.dz;
        r[i] = l.r, g[i] = l.g, b[i] = l.b, ok[i] = l.ok;
    }
    for (uint32_t m = lanes; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        o.sox[i] = ox[i], o.soy[i] = oy[i], o.soz[i] = oz[i];
        o.sdx[i] = dx[i], o.sdy[i] = dy[i], o.sdz[i] = dz[i];
        o.stf[i] = INFINITY;
        o.scr[i] = r[i], o.scg[i] = g[i], o.scb[i] = b[i];
        o.shadow[i] = ok[i];
    }
}

/// lightLanes in the variant that skips what no lane or light needs.

template <bool Rects>
void lightLanesOf(bool anySpec, bool anyGloss, const LightSelection& L, const uint32_t* light, int n,
                  const LanesIn& in, PacketShade& out) {
    if (anySpec && anyGloss)
        lightLanes<true, true, Rects>(L, light, n, in, out);
    else if (anySpec)
        lightLanes<true, false, Rects>(L, light, n, in, out);
    else if (anyGloss)
        lightLanes<false, true, Rects>(L, light, n, in, out);
    else
        lightLanes<false, false, Rects>(L, light, n, in, out);
}

} // namespace drt
