#include "renderer/integrator/packet/metallic_roughness_stage.h"

#include "renderer/integrator/packet/light_stage.h"
#include "renderer/integrator/packet/media_lanes.h"
#include "renderer/kernels/ambient_occlusion.h"
#include "renderer/kernels/pbr.h"

namespace drt {

namespace {

/// The metallic-roughness lanes' surfaces in SoA (zeros on the other lanes) and their masks.
struct PbrLanes {
    alignas(64) float kdR[kPacketSize], kdG[kPacketSize], kdB[kPacketSize];
    alignas(64) float f0R[kPacketSize], f0G[kPacketSize], f0B[kPacketSize];
    alignas(64) float f90[kPacketSize], f0d[kPacketSize], f90d[kPacketSize], alpha[kPacketSize];
    uint32_t lanes = 0, lit = 0, reflects = 0, glossy = 0, diffuse = 0; // diffuse: kd > 0
    PbrSurface at(int i) const {
        return {{kdR[i], kdG[i], kdB[i]}, {f0R[i], f0G[i], f0B[i]}, f90[i], f0d[i], f90d[i], alpha[i]};
    }
};

void gatherPbrLanes(const ShadeLanes& L, int n, PbrLanes& P) {
    for (int i = 0; i < kPacketSize; ++i)
        P.kdR[i] = P.kdG[i] = P.kdB[i] = P.f0R[i] = P.f0G[i] = P.f0B[i] = P.f90[i] = P.f0d[i] = P.f90d[i] =
            P.alpha[i] = 0.0f;
    for (int i = 0; i < n; ++i) {
        if (L.surface[i] != 3) continue;
        const Material& m = *L.mats[i];
        PbrSurface s = pbrSurface(m, L.laneColors[i]);
        P.kdR[i] = s.kd.x, P.kdG[i] = s.kd.y, P.kdB[i] = s.kd.z;
        P.f0R[i] = s.f0.x, P.f0G[i] = s.f0.y, P.f0B[i] = s.f0.z;
        P.f90[i] = s.f90, P.f0d[i] = s.f0d, P.f90d[i] = s.f90d, P.alpha[i] = s.alpha;
        uint32_t bit = 1u << i;
        P.lanes |= bit;
        P.lit |= lightSampled(m) ? bit : 0u;
        P.reflects |= m.reflects() ? bit : 0u;
        P.glossy |= m.glossy() ? bit : 0u;
        P.diffuse |= maxComponent(s.kd) > 0.0f ? bit : 0u;
    }
}

/// Light samples of a packet's lanes in SoA before they are kept.
struct ShadowLanes {
    alignas(64) float ox[kPacketSize], oy[kPacketSize], oz[kPacketSize];
    alignas(64) float dx[kPacketSize], dy[kPacketSize], dz[kPacketSize], tfar[kPacketSize];
    alignas(64) float r[kPacketSize], g[kPacketSize], b[kPacketSize];
    alignas(64) int32_t ok[kPacketSize];
    void set(int i, const LightLane& l) {
        ox[i] = l.ox, oy[i] = l.oy, oz[i] = l.oz, dx[i] = l.dx, dy[i] = l.dy, dz[i] = l.dz;
        tfar[i] = l.tfar, r[i] = l.r, g[i] = l.g, b[i] = l.b, ok[i] = l.ok;
    }
};

/// pbrLightLane over lanes [0, n), lane i lit by entryOf(i) (vectorised).
template <bool Rects, class EntryOf>
__attribute__((always_inline)) inline void lampPass(const PbrLanes& P, const ShadeLanes& L, const Ray16& ray,
                                                    const float* lu, const float* lv, int n, EntryOf entryOf,
                                                    ShadowLanes& o) {
    for (int i = 0; i < n; ++i)
        o.set(i,
              pbrLightLane<Rects>(P.at(i), {L.px[i], L.py[i], L.pz[i]}, L.off[i], {L.nx[i], L.ny[i], L.nz[i]},
                                  {L.gx[i], L.gy[i], L.gz[i]}, {ray.dirX[i], ray.dirY[i], ray.dirZ[i]},
                                  {L.wR[i], L.wG[i], L.wB[i]}, entryOf(i), lu[i], lv[i]));
}

/// The lanes that chose the environment: its diffuse part (constantEnvironmentLane over all lanes,
/// vectorised; a map's environmentLane lane by lane), scaled by what the diffuse part keeps.
void environmentPass(const LightSelection& S, const PbrLanes& P, const ShadeLanes& L, const Ray16& ray,
                     const float* lu, const float* lv, int n, uint32_t envLanes, ShadowLanes& o) {
    const EnvironmentLight& env = *S.environment;
    const glm::vec3 none(0.0f);
    auto kept = [&](int i, LightLane l) __attribute__((always_inline)) {
        float k = pbrDiffuseShareToward(P.at(i), -glm::vec3(ray.dirX[i], ray.dirY[i], ray.dirZ[i]),
                                        {l.dx, l.dy, l.dz});
        l.r *= k, l.g *= k, l.b *= k;
        return l;
    };
    if (!env.constant()) {
        for (uint32_t m = envLanes; m; m &= m - 1) {
            int i = __builtin_ctz(m);
            o.set(i,
                  kept(i, environmentLane(env, L.px[i], L.py[i], L.pz[i], L.off[i], L.nx[i], L.ny[i], L.nz[i],
                                          L.gx[i], L.gy[i], L.gz[i], ray.dirX[i], ray.dirY[i], ray.dirZ[i],
                                          {L.wR[i], L.wG[i], L.wB[i]}, {P.kdR[i], P.kdG[i], P.kdB[i]}, none,
                                          1.0f, none, S.environmentPdf, lu[i], lv[i], env.lobeFraction())));
        }
        return;
    }
    const glm::vec3 c = env.color();
    ShadowLanes e;
    for (int i = 0; i < n; ++i)
        e.set(i, kept(i, constantEnvironmentLane(c.x, c.y, c.z, L.px[i], L.py[i], L.pz[i], L.off[i], L.nx[i],
                                                 L.ny[i], L.nz[i], L.gx[i], L.gy[i], L.gz[i], ray.dirX[i],
                                                 ray.dirY[i], ray.dirZ[i], L.wR[i], L.wG[i], L.wB[i],
                                                 P.kdR[i], P.kdG[i], P.kdB[i], 0.0f, 0.0f, 0.0f, 1.0f, 0.0f,
                                                 0.0f, 0.0f, S.environmentPdf, lu[i], lv[i])));
    for (uint32_t m = envLanes; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        o.ox[i] = e.ox[i], o.oy[i] = e.oy[i], o.oz[i] = e.oz[i];
        o.dx[i] = e.dx[i], o.dy[i] = e.dy[i], o.dz[i] = e.dz[i], o.tfar[i] = e.tfar[i];
        o.r[i] = e.r[i], o.g[i] = e.g[i], o.b[i] = e.b[i], o.ok[i] = e.ok[i];
    }
}

/// One light sample per lit lane, chosen by power (the environment last), into the packet's shadow
/// rays for those lanes, dimmed by the media on the way.
void lightPbrLanes(const ShadingContext& ctx, const Ray16& ray, int n, const SampleLanes& keys,
                   const ShadeLanes& L, const PbrLanes& P, PacketShade& out) {
    const LightSelection& S = ctx.lightSelection;
    if (P.lit == 0 || S.choices() == 0) return;
    LaneLightChoices c;
    chooseLaneLights(ctx, keys, n, c);
    const float *lu = c.lu, *lv = c.lv;
    const uint32_t *light = c.light, *lamp = c.lamp;
    const uint32_t envLanes = c.environment & P.lit;
    ShadowLanes o;
    if (!S.lights.empty() && (P.lit & ~envLanes) != 0) {
        if (S.rectsOnly)
            withLaneLights(
                S, lamp, n, [&](auto entryOf) __attribute__((always_inline)) {
                    lampPass<true>(P, L, ray, lu, lv, n, entryOf, o);
                });
        else
            withLaneLights(
                S, lamp, n, [&](auto entryOf) __attribute__((always_inline)) {
                    lampPass<false>(P, L, ray, lu, lv, n, entryOf, o);
                });
    }
    if (envLanes) environmentPass(S, P, L, ray, lu, lv, n, envLanes, o);
    uint32_t shadows = 0;
    for (uint32_t m = P.lit; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        out.sox[i] = o.ox[i], out.soy[i] = o.oy[i], out.soz[i] = o.oz[i];
        out.sdx[i] = o.dx[i], out.sdy[i] = o.dy[i], out.sdz[i] = o.dz[i], out.stf[i] = o.tfar[i];
        out.scr[i] = o.r[i], out.scg[i] = o.g[i], out.scb[i] = o.b[i];
        out.shadow[i] = o.ok[i];
        out.shadowLight[i] = light[i];
        shadows |= uint32_t(o.ok[i] != 0) << i;
    }
    if (ctx.media) dimShadowLanes(*ctx.media, n, shadows, out);
}

/// The lit lanes' AO rays (the plain surfaces' occlusionSurfaceLanes, the diffuse part's), appended.
void occlusionPbrLanes(const ShadingContext& ctx, const Ray16& ray, const SampleLanes& keys,
                       const ShadeLanes& L, const PbrLanes& P, PacketShade& out) {
    const EnvironmentLight& env = *ctx.lightSelection.ambient;
    const int count = ctx.settings.aoSamples, from = out.aoCount;
    alignas(64) float u[kPacketSize], v[kPacketSize];
    ctx.sampler.get2DLanes(keys, Dim::Ao, u, v);
    int j = from;
    for (uint32_t m = P.lit; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        glm::vec3 org(L.px[i] + L.gx[i] * L.off[i], L.py[i] + L.gy[i] * L.off[i],
                      L.pz[i] + L.gz[i] * L.off[i]);
        glm::vec3 d(ray.dirX[i], ray.dirY[i], ray.dirZ[i]);
        for (int k = 0; k < count; ++k) {
            AoLane a = aoLane(env, {L.nx[i], L.ny[i], L.nz[i]}, {L.gx[i], L.gy[i], L.gz[i]}, d,
                              {L.wR[i], L.wG[i], L.wB[i]}, {P.kdR[i], P.kdG[i], P.kdB[i]}, glm::vec3(0.0f),
                              aoPatternPoint(uint32_t(k), uint32_t(count), u[i], v[i]), count);
            if (!a.ok) continue;
            float share = pbrDiffuseShareToward(P.at(i), -d, {a.x, a.y, a.z});
            out.aox[j] = org.x, out.aoy[j] = org.y, out.aoz[j] = org.z;
            out.aodx[j] = a.x, out.aody[j] = a.y, out.aodz[j] = a.z;
            out.aor[j] = a.r * share, out.aog[j] = a.g * share, out.aob[j] = a.b * share;
            out.aoLane[j] = uint8_t(i);
            ++j;
        }
    }
    out.aoCount = j;
    dimAoRays(ctx, from, out);
}

/// Which lanes take a diffuse bounce instead of their reflection (the plain surfaces'
/// chooseDiffuseBounces with the model's diffuse part and Fresnel).
void choosePbrBounces(const ShadingContext& ctx, const Ray16& ray, const PathState* st, int n,
                      const SampleLanes& keys, const PbrLanes& P, const ShadeLanes& L, const float* gu,
                      const float* gv, DiffuseBounces& d) {
    const int limit = ctx.settings.diffuseBounces;
    alignas(64) float p[kPacketSize];
    alignas(64) int32_t can[kPacketSize]; // a diffuse part and a bounce left on the path
    for (int i = 0; i < kPacketSize; ++i)
        can[i] = int32_t((P.diffuse >> i) & 1u) & int32_t(i < n && int(st[i].diffuse) < limit);
    int32_t split = 0;
    for (int i = 0; i < n; ++i) {
        glm::vec3 dir(ray.dirX[i], ray.dirY[i], ray.dirZ[i]);
        DiffuseLane l =
            diffuseLane(L.nx[i], L.ny[i], L.nz[i], L.gx[i], L.gy[i], L.gz[i], dir.x, dir.y, dir.z, L.wR[i],
                        L.wG[i], L.wB[i], P.kdR[i], P.kdG[i], P.kdB[i], 0.0f, 0.0f, 0.0f, gu[i], gv[i]);
        PbrSurface s = P.at(i);
        float k = pbrDiffuseShareToward(s, -dir, {l.x, l.y, l.z});
        l.r *= k, l.g *= k, l.b *= k;
        bool reflects = (P.reflects >> i) & 1u;
        glm::vec3 f = pbrReflectionEstimate(s, -(L.nx[i] * dir.x + L.ny[i] * dir.y + L.nz[i] * dir.z));
        glm::vec3 g(reflects ? L.wR[i] * f.x : 0.0f, reflects ? L.wG[i] * f.y : 0.0f,
                    reflects ? L.wB[i] * f.z : 0.0f);
        float choice = diffuseChoice({l.r, l.g, l.b}, g);
        p[i] = (can[i] & l.ok) ? choice : 0.0f;
        split |= int32_t(p[i] > 0.0f) & int32_t(p[i] < 1.0f);
        d.x[i] = l.x, d.y[i] = l.y, d.z[i] = l.z;
        d.r[i] = l.r, d.g[i] = l.g, d.b[i] = l.b;
    }
    alignas(64) float u[kPacketSize] = {};
    if (split) ctx.sampler.get1DLanes(keys, Dim::Split, u);
    for (int i = 0; i < n; ++i) {
        bool diffuse = p[i] > 0.0f && (p[i] >= 1.0f || u[i] < p[i]);
        d.lanes |= uint32_t(diffuse) << i;
        float k = diffuse ? 1.0f / p[i] : 1.0f;
        d.r[i] *= k, d.g[i] *= k, d.b[i] *= k;
        d.reflectScale[i] = diffuse ? 0.0f : (p[i] > 0.0f ? 1.0f / (1.0f - p[i]) : 1.0f);
    }
}

} // namespace

void dimAoRays(const ShadingContext& ctx, int from, PacketShade& out) {
    if (!ctx.media) return;
    for (int c = from; c < out.aoCount; c += kPacketSize) {
        int m = std::min(kPacketSize, out.aoCount - c);
        alignas(64) float tfar[kPacketSize], t[kPacketSize];
        for (int i = 0; i < kPacketSize; ++i)
            tfar[i] = ctx.settings.aoDistance;
        SegmentLanes s{out.aox + c, out.aoy + c, out.aoz + c, out.aodx + c, out.aody + c, out.aodz + c, tfar};
        for (uint32_t k = mediaLanes(*ctx.media, m, (1u << m) - 1u, s, t); k; k &= k - 1) {
            int i = __builtin_ctz(k);
            out.aor[c + i] *= t[i], out.aog[c + i] *= t[i], out.aob[c + i] *= t[i];
        }
    }
}

void shadeMetallicRoughnessLanes(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n,
                                 const SampleLanes& keys, const ShadeLanes& L, PacketShade& out) {
    PbrLanes P;
    gatherPbrLanes(L, n, P);
    const Ray16& ray = rh.ray;
    lightPbrLanes(ctx, ray, n, keys, L, P, out);
    if (ctx.lightSelection.ambient && ctx.settings.aoDistance > 0.0f && P.lit)
        occlusionPbrLanes(ctx, ray, keys, L, P, out);
    // The continuation: a diffuse bounce where the path may take one more, or the GGX reflection.
    const bool bounces = ctx.settings.diffuseBounces > 0 && P.diffuse != 0;
    alignas(64) float gu[kPacketSize] = {}, gv[kPacketSize] = {};
    if (P.glossy || bounces) ctx.sampler.get2DLanes(keys, Dim::Gloss, gu, gv);
    DiffuseBounces d;
    if (bounces) choosePbrBounces(ctx, ray, st, n, keys, P, L, gu, gv, d);
    if (P.reflects) {
        ReflectionLanes r;
        alignas(64) float scale[kPacketSize];
        alignas(64) int32_t reflects[kPacketSize];
        for (int i = 0; i < kPacketSize; ++i) {
            scale[i] = bounces ? d.reflectScale[i] : 1.0f;
            reflects[i] = int32_t((P.reflects >> i) & 1u);
        }
        for (int i = 0; i < n; ++i) { // (plain float stores and bitwise flags: the loop vectorises)
            PbrReflection l =
                samplePbrReflection(P.at(i), {L.nx[i], L.ny[i], L.nz[i]}, {L.gx[i], L.gy[i], L.gz[i]},
                                    -glm::vec3(ray.dirX[i], ray.dirY[i], ray.dirZ[i]), {gu[i], gv[i]});
            float k = scale[i];
            float tr = L.wR[i] * l.weight.x * k, tg = L.wG[i] * l.weight.y * k, tb = L.wB[i] * l.weight.z * k;
            r.x[i] = l.dir.x, r.y[i] = l.dir.y, r.z[i] = l.dir.z;
            r.r[i] = tr, r.g[i] = tg, r.b[i] = tb;
            r.pdf[i] = l.pdf;
            r.ok[i] = reflects[i] & int32_t(l.ok) & int32_t(k > 0.0f) &
                      int32_t((tr >= kMinWeight) | (tg >= kMinWeight) | (tb >= kMinWeight));
        }
        reflectionFates(ctx, st, n, keys, L, r, false, out);
    }
    if (d.lanes) bounceDiffuseLanes(ctx, st, keys, L, d, out);
}

} // namespace drt
