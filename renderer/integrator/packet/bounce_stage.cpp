#include "renderer/integrator/packet/bounce_stage.h"

#include <algorithm>

#include "renderer/integrator/packet/metallic_roughness_stage.h"

#include "renderer/kernels/ambient_occlusion.h"
#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/fate.h"

namespace drt {

void occlusionSurfaceLanes(const ShadingContext& ctx, const Ray16& ray, int n, const SampleLanes& keys,
                           const ShadeLanes& L, PacketShade& out) {
    const EnvironmentLight& env = *ctx.lightSelection.ambient;
    const int count = ctx.settings.aoSamples;
    alignas(64) float u[kPacketSize], v[kPacketSize];
    ctx.sampler.get2DLanes(keys, Dim::Ao, u, v);
    int j = 0;
    for (int i = 0; i < n; ++i) {
        if (L.surface[i] != 1) continue;
        glm::vec3 org(L.px[i] + L.gx[i] * L.off[i], L.py[i] + L.gy[i] * L.off[i],
                      L.pz[i] + L.gz[i] * L.off[i]);
        for (int k = 0; k < count; ++k) {
            AoLane a = aoLane(env, {L.nx[i], L.ny[i], L.nz[i]}, {L.gx[i], L.gy[i], L.gz[i]},
                              {ray.dirX[i], ray.dirY[i], ray.dirZ[i]}, {L.wR[i], L.wG[i], L.wB[i]},
                              {L.kdR[i], L.kdG[i], L.kdB[i]}, {L.rfR[i], L.rfG[i], L.rfB[i]},
                              aoPatternPoint(uint32_t(k), uint32_t(count), u[i], v[i]), count);
            if (!a.ok) continue;
            out.aox[j] = org.x, out.aoy[j] = org.y, out.aoz[j] = org.z;
            out.aodx[j] = a.x, out.aody[j] = a.y, out.aodz[j] = a.z;
            out.aor[j] = a.r, out.aog[j] = a.g, out.aob[j] = a.b;
            out.aoLane[j] = uint8_t(i);
            ++j;
        }
    }
    out.aoCount = j;
    dimAoRays(ctx, 0, out);
}

void chooseDiffuseBounces(const ShadingContext& ctx, const Ray16& ray, const PathState* st, int n,
                          const SampleLanes& keys, const ShadeLanes& L, const float* gu, const float* gv,
                          DiffuseBounces& d) {
    const int limit = ctx.settings.diffuseBounces;
    // The lanes that may bounce, first (the states are an array of structures: read lane by lane, they
    // kept the loop below from vectorising, as did writing into `d`, which might alias `L`).
    alignas(64) int32_t may[kPacketSize];
    for (int i = 0; i < n; ++i)
        may[i] = int32_t(L.surface[i] == 1) & int32_t(int(st[i].diffuse) < limit);
    alignas(64) float p[kPacketSize], x[kPacketSize], y[kPacketSize], z[kPacketSize];
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
    int32_t split = 0;
    for (int i = 0; i < n; ++i) {
        DiffuseLane l = diffuseLane(L.nx[i], L.ny[i], L.nz[i], L.gx[i], L.gy[i], L.gz[i], ray.dirX[i],
                                    ray.dirY[i], ray.dirZ[i], L.wR[i], L.wG[i], L.wB[i], L.kdR[i], L.kdG[i],
                                    L.kdB[i], L.rfR[i], L.rfG[i], L.rfB[i], gu[i], gv[i]);
        int32_t can = may[i] & l.ok;
        float cosO = -(L.nx[i] * ray.dirX[i] + L.ny[i] * ray.dirY[i] + L.nz[i] * ray.dirZ[i]);
        bool reflects = (L.rfR[i] > 0.0f) | (L.rfG[i] > 0.0f) | (L.rfB[i] > 0.0f);
        glm::vec3 gl = reflects
                           ? glm::vec3(L.wR[i] * schlick(cosO, L.rfR[i]), L.wG[i] * schlick(cosO, L.rfG[i]),
                                       L.wB[i] * schlick(cosO, L.rfB[i]))
                           : glm::vec3(0.0f);
        p[i] = can ? diffuseChoice({l.r, l.g, l.b}, gl) : 0.0f;
        split |= int32_t(p[i] > 0.0f) & int32_t(p[i] < 1.0f);
        x[i] = l.x, y[i] = l.y, z[i] = l.z;
        r[i] = l.r, g[i] = l.g, b[i] = l.b;
    }
    alignas(64) float u[kPacketSize] = {};
    if (split) ctx.sampler.get1DLanes(keys, Dim::Split, u);
    for (int i = 0; i < n; ++i) {
        bool diffuse = p[i] > 0.0f && u[i] < p[i];
        d.lanes |= uint32_t(diffuse) << i;
        float k = diffuse ? 1.0f / p[i] : 1.0f;
        d.x[i] = x[i], d.y[i] = y[i], d.z[i] = z[i];
        d.r[i] = r[i] * k, d.g[i] = g[i] * k, d.b[i] = b[i] * k;
        d.reflectScale[i] = diffuse ? 0.0f : (p[i] > 0.0f ? 1.0f / (1.0f - p[i]) : 1.0f);
    }
}

void bounceDiffuseLanes(const ShadingContext& ctx, const PathState* st, const SampleLanes& keys,
                        const ShadeLanes& L, const DiffuseBounces& d, PacketShade& out) {
    const ShadingSettings& rs = ctx.settings;
    const int n = keys.count;
    alignas(64) float roulette[kPacketSize] = {};
    int32_t weak = 0;
    for (int i = 0; i < n; ++i)
        weak |=
            int32_t((d.lanes >> i) & 1u) & int32_t(throughput(d.r[i], d.g[i], d.b[i]) < rs.rouletteWeight);
    if (weak) ctx.sampler.get1DLanes(keys, Dim::Roulette, roulette);
    // The fates over the lanes (vectorised), then the traced lanes' rays one by one.
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
    alignas(64) int32_t traced[kPacketSize];
    for (int i = 0; i < n; ++i) {
        FateLane f = fateLane(int32_t((d.lanes >> i) & 1u), L.depth[i], kMaxPathDepth, rs.rouletteWeight,
                              d.r[i], d.g[i], d.b[i], roulette[i]);
        r[i] = f.r, g[i] = f.g, b[i] = f.b, traced[i] = f.traced;
    }
    for (uint32_t m = d.lanes; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        if (!traced[i]) continue;
        out.child[i] = 1;
        out.childType[i] = RayType::Diffuse;
        out.cox[i] = L.px[i] + L.gx[i] * L.off[i];
        out.coy[i] = L.py[i] + L.gy[i] * L.off[i];
        out.coz[i] = L.pz[i] + L.gz[i] * L.off[i];
        out.cdx[i] = d.x[i], out.cdy[i] = d.y[i], out.cdz[i] = d.z[i];
        setDiffuseChildState(out.childState[i], st[i], {r[i], g[i], b[i]});
    }
}

void reflectionFates(const ShadingContext& ctx, const PathState* st, int n, const SampleLanes& keys,
                     const ShadeLanes& L, const ReflectionLanes& lobe, bool wholePacket, PacketShade& out) {
    const ShadingSettings& rs = ctx.settings;
    // Whether some lane's reflection is weak enough for Russian roulette (a reduction).
    int32_t anyWeak = 0;
    for (int i = 0; i < n; ++i)
        anyWeak |= lobe.ok[i] & int32_t(throughput(lobe.r[i], lobe.g[i], lobe.b[i]) < rs.rouletteWeight) &
                   int32_t(L.depth[i] + 1 <= rs.maxDepth);
    // Roulette values for the packet when some lane's reflection is weak.
    alignas(64) float roulette[kPacketSize] = {};
    if (anyWeak) ctx.sampler.get1DLanes(keys, Dim::Roulette, roulette);
    // The reflection rays' origins over all lanes (vectorised; only traced lanes' are used).
    alignas(64) float rox[kPacketSize], roy[kPacketSize], roz[kPacketSize];
    for (int i = 0; i < n; ++i) {
        rox[i] = L.px[i] + L.gx[i] * L.off[i];
        roy[i] = L.py[i] + L.gy[i] * L.off[i];
        roz[i] = L.pz[i] + L.gz[i] * L.off[i];
    }
    // fateLane over all lanes (vectorised, no branch per lane).
    alignas(64) float fR[kPacketSize], fG[kPacketSize], fB[kPacketSize];
    alignas(64) int32_t traced[kPacketSize];
    uint32_t tracedMask = 0, environmentMask = 0;
    for (int i = 0; i < n; ++i) {
        FateLane f = fateLane(lobe.ok[i], L.depth[i], rs.maxDepth, rs.rouletteWeight, lobe.r[i], lobe.g[i],
                              lobe.b[i], roulette[i]);
        fR[i] = f.r;
        fG[i] = f.g;
        fB[i] = f.b;
        traced[i] = f.traced;
        environmentMask |= uint32_t(f.environment) << i;
        tracedMask |= uint32_t(f.traced) << i;
    }
    for (uint32_t m = environmentMask; m; m &= m - 1) { // past the depth limit: rare
        int i = __builtin_ctz(m);
        glm::vec3 e = glm::vec3(fR[i], fG[i], fB[i]) *
                      skyRadiance(ctx, {lobe.x[i], lobe.y[i], lobe.z[i]}, lobe.pdf[i] == 0.0f);
        out.r[i] += e.x;
        out.g[i] += e.y;
        out.b[i] += e.z;
    }
    // The traced lanes' rays: over every lane when the caller has no other lane's child to keep
    // (vectorised; only those with child set are read), else lane by lane; then their path states.
    auto writeChild = [&](int i, int32_t child) __attribute__((always_inline)) {
        out.child[i] = child;
        out.childType[i] = RayType::Reflection;
        out.cox[i] = rox[i], out.coy[i] = roy[i], out.coz[i] = roz[i];
        out.cdx[i] = lobe.x[i], out.cdy[i] = lobe.y[i], out.cdz[i] = lobe.z[i];
    };
    if (tracedMask && wholePacket) {
        for (int i = 0; i < n; ++i)
            writeChild(i, traced[i]);
    } else {
        for (uint32_t m = tracedMask; m; m &= m - 1)
            writeChild(__builtin_ctz(m), 1);
    }
    for (uint32_t m = tracedMask; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        setChildState(out.childState[i], st[i], {fR[i], fG[i], fB[i]}, lobe.pdf[i]);
    }
}

} // namespace drt
