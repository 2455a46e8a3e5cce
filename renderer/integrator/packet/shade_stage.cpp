#include <cassert>
#include <cstddef>
#include <cstring>

#include "renderer/integrator/dielectric.h"
#include "renderer/integrator/packet/bounce_stage.h"
#include "renderer/integrator/packet/light_stage.h"
#include "renderer/integrator/packet/media_lanes.h"
#include "renderer/integrator/packet/metallic_roughness_stage.h"
#include "renderer/integrator/packet/simd.h"
#include "renderer/integrator/shading.h"
#include "renderer/kernels/bsdf.h"
#include "renderer/kernels/fate.h"
#include "renderer/kernels/offset.h"
#include "renderer/kernels/surface.h"

/// The packet shade stage: a traced packet's hits in SoA, then its lanes' materials, path states,
/// dielectric splits, direct lighting and reflections, each a pass over the lanes (vectorised) with
/// the few per-lane cases (misses, textures, emission, glass) finished one lane at a time.
namespace drt {

namespace {

/// The lanes' materials and interpolated vertex normals (loads first, in one short loop, so that the
/// lanes' cache misses overlap), then the normals facing the rays and the hit points (vectorised).
/// Misses take the environment here.
void gatherHits(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n, ShadeLanes& L,
                PacketShade& out) {
    const Scene& scene = ctx.scene;
    const Ray16& ray = rh.ray;
    const int32_t missId = int32_t(scene.materials.size());
    alignas(64) float snx[kPacketSize], sny[kPacketSize], snz[kPacketSize];
    // A packet whose lanes all hit one triangle of a still mesh (most camera packets at 16 spp:
    // one pixel's samples) loads its vertex normals once.
    uint32_t otherTriangle = 0; // an OR reduction (vectorised)
    for (int i = 0; i < n; ++i) // (from 0, as the reductions below: 16 lanes make one vector)
        otherTriangle |= (rh.hit.geomID[i] ^ rh.hit.geomID[0]) | (rh.hit.primID[i] ^ rh.hit.primID[0]) |
                         (rh.hit.instID[i] ^ rh.hit.instID[0]);
    bool oneTriangle = n > 0 && rh.hit.geomID[0] != kInvalidId && otherTriangle == 0;
    if (oneTriangle) {
        const Mesh& mesh = scene.meshes[rh.hit.geomID[0]];
        uint32_t inst = rh.hit.instID[0];
        oneTriangle = !mesh.normals.empty() && mesh.normalsClose.empty() && mesh.tangents.empty() &&
                      (inst == kInvalidId || !scene.instances[inst].moving()); // (its lanes' own times)
    }
    if (oneTriangle) {
        const Mesh& mesh = scene.meshes[rh.hit.geomID[0]];
        const Material* m = &scene.materials[mesh.material];
        glm::vec3 n0, n1, n2;
        cornerNormalsOf(mesh, rh.hit.primID[0], n0, n1, n2);
        for (int i = 0; i < n; ++i) {
            L.mats[i] = m;
            L.matId[i] = int32_t(mesh.material);
            // fetchVertexNormal's interpolation (the same bits).
            float u = rh.hit.u[i], v = rh.hit.v[i];
            snx[i] = interpolateCorners(n0.x, n1.x, n2.x, u, v);
            sny[i] = interpolateCorners(n0.y, n1.y, n2.y, u, v);
            snz[i] = interpolateCorners(n0.z, n1.z, n2.z, u, v);
        }
        if (rh.hit.instID[0] != kInvalidId) { // (an instance's: turned into world space, as placedNormal)
            const glm::mat3& turn = scene.instances[rh.hit.instID[0]].place.normalToWorld;
            for (int i = 0; i < n; ++i) {
                glm::vec3 w = turnNormal(turn, {snx[i], sny[i], snz[i]});
                snx[i] = w.x, sny[i] = w.y, snz[i] = w.z;
            }
        }
    }
    // Other packets: a plain lane's (a still mesh's, not instanced or normal-mapped) corner normals
    // in SoA, interpolated together below; the rest lane by lane.
    alignas(64) float c[9][kPacketSize];
    uint32_t plain = 0;
    for (int i = 0; i < n && !oneTriangle; ++i) {
        uint32_t g = rh.hit.geomID[i];
        if (g != kInvalidId && rh.hit.instID[i] == kInvalidId) {
            const Mesh& mesh = scene.meshes[g];
            if (!mesh.normals.empty() && mesh.normalsClose.empty() && mesh.tangents.empty()) {
                L.mats[i] = &scene.materials[mesh.material];
                L.matId[i] = int32_t(mesh.material);
                glm::vec3 n0, n1, n2;
                cornerNormalsOf(mesh, rh.hit.primID[i], n0, n1, n2);
                c[0][i] = n0.x, c[1][i] = n0.y, c[2][i] = n0.z, c[3][i] = n1.x, c[4][i] = n1.y;
                c[5][i] = n1.z, c[6][i] = n2.x, c[7][i] = n2.y, c[8][i] = n2.z;
                plain |= 1u << i;
                continue;
            }
        }
        for (float* w : c)
            w[i] = 0.0f;
        if (g == kInvalidId) {
            L.mats[i] = nullptr;
            L.matId[i] = missId;
            snx[i] = sny[i] = snz[i] = 0.0f;
            glm::vec3 e = missRadiance(ctx, st[i], {ray.dirX[i], ray.dirY[i], ray.dirZ[i]});
            out.r[i] = e.x;
            out.g[i] = e.y;
            out.b[i] = e.z;
            continue;
        }
        const Mesh& mesh = scene.meshes[g];
        L.mats[i] = &scene.materials[mesh.material];
        L.matId[i] = int32_t(mesh.material);
        Placement own;
        const Placement* pl = hitPlacement(scene, rh.hit.instID[i], ray.time[i], own);
        glm::vec3 sn = placedNormal(
            pl, fetchVertexNormal(mesh, rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], ray.time[i]));
        if (!mesh.tangents.empty()) // (a normal map)
            sn = normalMapped(scene, mesh, *L.mats[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                              meshDistance(pl, ray.tfar[i]), ctx.pixelSpread, sn, pl);
        snx[i] = sn.x;
        sny[i] = sn.y;
        snz[i] = sn.z;
    }
    if (plain) // fetchVertexNormal's interpolation (the same bits), over all lanes
        for (int i = 0; i < n; ++i) {
            float u = rh.hit.u[i], v = rh.hit.v[i];
            bool p = (plain >> i) & 1u;
            snx[i] = p ? interpolateCorners(c[0][i], c[3][i], c[6][i], u, v) : snx[i];
            sny[i] = p ? interpolateCorners(c[1][i], c[4][i], c[7][i], u, v) : sny[i];
            snz[i] = p ? interpolateCorners(c[2][i], c[5][i], c[8][i], u, v) : snz[i];
        }
    for (int i = 0; i < n; ++i) {
        LaneFrame f = laneFrame(ray.dirX[i], ray.dirY[i], ray.dirZ[i], rh.hit.ngX[i], rh.hit.ngY[i],
                                rh.hit.ngZ[i], snx[i], sny[i], snz[i]);
        L.nx[i] = f.nx;
        L.ny[i] = f.ny;
        L.nz[i] = f.nz;
        L.gx[i] = f.gx;
        L.gy[i] = f.gy;
        L.gz[i] = f.gz;
        L.front[i] = f.front;
        L.px[i] = ray.orgX[i] + ray.dirX[i] * ray.tfar[i];
        L.py[i] = ray.orgY[i] + ray.dirY[i] * ray.tfar[i];
        L.pz[i] = ray.orgZ[i] + ray.dirZ[i] * ray.tfar[i];
        L.off[i] = originOffset({L.px[i], L.py[i], L.pz[i]}, {f.gx, f.gy, f.gz},
                                hitReach({ray.dirX[i], ray.dirY[i], ray.dirZ[i]}, ray.tfar[i]));
    }
}

/// Lane i's kind and parameters from material record m.
__attribute__((always_inline)) inline void setLaneMaterial(ShadeLanes& L, int i, const ShadeMaterial& m) {
    L.surface[i] = m.surface;
    L.kdR[i] = m.kd[0], L.kdG[i] = m.kd[1], L.kdB[i] = m.kd[2];
    L.ksR[i] = m.ks[0], L.ksG[i] = m.ks[1], L.ksB[i] = m.ks[2];
    L.rfR[i] = m.rf[0], L.rfG[i] = m.rf[1], L.rfB[i] = m.rf[2];
    L.phongN[i] = m.phongN;
    L.glossN[i] = m.glossN;
}

/// One plain material on every lane: its parameters broadcast (a copy: the lanes' stores cannot
/// change it, so the broadcast loop vectorises).
void broadcastMaterial(const ShadeMaterial m, int n, ShadeLanes& L) {
    L.lit = m.lit ? n : 0;
    L.reflective = m.reflects ? n : 0;
    L.glossy = m.glossy ? n : 0;
    L.anySpec = (m.ks[0] > 0.0f) | (m.ks[1] > 0.0f) | (m.ks[2] > 0.0f);
    L.anyGloss = m.glossy != 0;
    for (int i = 0; i < n; ++i)
        setLaneMaterial(L, i, m);
}

/// Each lane's material record, without branches (misses and glass get zeros: their results are
/// dropped): by permutes or gathers from the records' columns (AVX-512) or a copy per lane.
/// Returns the mask of lanes whose material is special (textured, emitting or glass).
uint32_t lookUpMaterials(const ShadeMaterial* records, const ShadeMaterialLanes* columns, int n,
                         ShadeLanes& L) {
    using Lanes = ShadeMaterialLanes;
    if (simd::kPermutes && n == kPacketSize && columns && columns->count > 0) {
        // Each word of the lanes' records: a permute (up to 32 records) or a gather (more). The flags
        // are 0 or 1: the masks of non-zero words count the lanes.
        const uint32_t* id = reinterpret_cast<const uint32_t*>(L.matId); // (material indices: >= 0)
        auto lanesOf = [&](int w, uint32_t* dst) {
            return simd::lookUp16(columns->column(w), size_t(columns->count), id, dst);
        };
        float* floats[Lanes::kFloatWords] = {L.kdR, L.kdG, L.kdB, L.ksR,    L.ksG,   L.ksB,
                                             L.rfR, L.rfG, L.rfB, L.phongN, L.glossN};
        for (int w = 0; w < Lanes::kFloatWords; ++w)
            lanesOf(Lanes::kKd + w, reinterpret_cast<uint32_t*>(floats[w])); // (a float's bits)
        lanesOf(Lanes::kSurface, reinterpret_cast<uint32_t*>(L.surface));
        alignas(64) uint32_t flag[kPacketSize];
        L.lit = __builtin_popcount(lanesOf(Lanes::kLit, flag));
        L.reflective = __builtin_popcount(lanesOf(Lanes::kReflects, flag));
        L.glossy = __builtin_popcount(lanesOf(Lanes::kGlossy, flag));
        return lanesOf(Lanes::kSpecial, flag);
    }
    uint32_t special = 0;
    for (int i = 0; i < n; ++i) {
        const ShadeMaterial& r = records[L.matId[i]];
        setLaneMaterial(L, i, r);
        L.lit += r.lit;
        L.reflective += r.reflects;
        L.glossy += r.glossy;
        special |= uint32_t(r.special) << i;
    }
    return special;
}

/// The special lanes one by one: textured colours, emission (with its MIS weight) and glass.
void finishSpecialLanes(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, uint32_t special,
                        ShadeLanes& L, PacketShade& out) {
    const Scene& scene = ctx.scene;
    const Ray16& ray = rh.ray;
    for (uint32_t rest = special; rest; rest &= rest - 1) {
        int i = __builtin_ctz(rest);
        const Material* m = L.mats[i];
        const Mesh& mesh = scene.meshes[rh.hit.geomID[i]];
        Placement own;
        SurfaceColors col =
            m->textured()
                ? texturedColors(
                      scene, ctx.pixelSpread, mesh, *m, rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                      meshDistance(hitPlacement(scene, rh.hit.instID[i], ray.time[i], own), ray.tfar[i]))
                : untexturedColors(*m);
        // (a lamp a diffuse bounce finds: light-sampled at the bounce)
        bool sampled = st[i].viaDiffuse && mesh.light >= 0;
        if (L.front[i] && maxComponent(col.emission) > 0.0f && !sampled) {
            glm::vec3 e = st[i].weight * col.emission *
                          emitterWeight(ctx.lightSelection, mesh.light, st[i].lobePdf,
                                        {ray.dirX[i], ray.dirY[i], ray.dirZ[i]}, ray.tfar[i]);
            out.r[i] += e.x;
            out.g[i] += e.y;
            out.b[i] += e.z;
        }
        if (m->dielectric || m->metallicRoughness) {
            L.dielectric += m->dielectric ? 1 : 0;
            L.metallicRoughness += m->metallicRoughness ? 1 : 0;
            L.laneHits[i] = {{L.px[i], L.py[i], L.pz[i]},
                             {L.nx[i], L.ny[i], L.nz[i]},
                             {L.gx[i], L.gy[i], L.gz[i]},
                             L.front[i] != 0,
                             m,
                             L.off[i]};
            L.laneColors[i] = col;
        } else {
            L.kdR[i] = col.diffuse.x;
            L.kdG[i] = col.diffuse.y;
            L.kdB[i] = col.diffuse.z;
            L.rfR[i] = col.reflect.x;
            L.rfG[i] = col.reflect.y;
            L.rfB[i] = col.reflect.z;
        }
    }
}

/// The lanes' materials: their kind and parameters in SoA, and what the packet needs.
void gatherMaterials(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n, ShadeLanes& L,
                     PacketShade& out) {
    std::vector<ShadeMaterial> own; // (callers that did not make them: made here)
    if (!ctx.materials) own = shadeMaterials(ctx.scene.materials);
    const ShadeMaterial* records = ctx.materials ? ctx.materials : own.data();
    int32_t otherMaterial = 0; // an OR reduction (vectorised)
    for (int i = 0; i < n; ++i)
        otherMaterial |= L.matId[i] ^ L.matId[0];
    if (n > 0 && otherMaterial == 0 && records[L.matId[0]].surface == 1 && !records[L.matId[0]].special)
        return broadcastMaterial(records[L.matId[0]], n, L);
    uint32_t special = lookUpMaterials(records, ctx.materialLanes, n, L);
    finishSpecialLanes(ctx, rh, st, special, L, out);
    // OR reductions in int32 (bools have no vector type: the loop ran lane by lane).
    int32_t spec = 0, gloss = 0;
    for (int i = 0; i < n; ++i) {
        spec |= int32_t(L.ksR[i] > 0.0f) | int32_t(L.ksG[i] > 0.0f) | int32_t(L.ksB[i] > 0.0f);
        int32_t reflects = int32_t(L.rfR[i] > 0.0f) | int32_t(L.rfG[i] > 0.0f) | int32_t(L.rfB[i] > 0.0f);
        gloss |= int32_t(L.glossN[i] > 0.0f) & reflects;
    }
    L.anySpec = spec != 0;
    L.anyGloss = gloss != 0;
}

/// The states' throughput, depth and (unless the caller has them) sample keys in SoA: a full packet
/// by strided gathers (AVX-512: the same words), else lane by lane (scalar stores that the vector
/// loops then read back stalled on store forwarding).
void gatherStates(const PathState* st, int n, bool haveKeys, ShadeLanes& L, SampleLanes& keys) {
    static_assert(sizeof(PathState) % 4 == 0 && offsetof(PathState, weight) == 0 &&
                      offsetof(PathState, key) + offsetof(SampleKey, pixel) == 12 &&
                      offsetof(PathState, key) + offsetof(SampleKey, sample) == 20 &&
                      offsetof(PathState, key) + offsetof(SampleKey, bounce) == 24,
                  "the gathers read a PathState's weight, key and depth as words");
    constexpr int kStride = int(sizeof(PathState) / 4), kKey = int(offsetof(PathState, key) / 4);
    constexpr int kDepth = int(offsetof(PathState, depth) / 4);
    if (simd::kPermutes && n == kPacketSize) {
        simd::gatherWords(st, kStride, 0, ~0u, reinterpret_cast<uint32_t*>(L.wR));
        simd::gatherWords(st, kStride, 1, ~0u, reinterpret_cast<uint32_t*>(L.wG));
        simd::gatherWords(st, kStride, 2, ~0u, reinterpret_cast<uint32_t*>(L.wB));
        simd::gatherWords(st, kStride, kDepth, 0xffu,
                          reinterpret_cast<uint32_t*>(L.depth)); // depth: the low byte
        if (haveKeys) return;
        simd::gatherWords(st, kStride, kKey, ~0u, reinterpret_cast<uint32_t*>(keys.x));
        simd::gatherWords(st, kStride, kKey + 1, ~0u, reinterpret_cast<uint32_t*>(keys.y));
        simd::gatherWords(st, kStride, kKey + 2, ~0u, reinterpret_cast<uint32_t*>(keys.sample));
        simd::gatherWords(st, kStride, kKey + 3, ~0u, reinterpret_cast<uint32_t*>(keys.bounce));
        keys.summarize(n);
        return;
    }
    for (int i = 0; i < n; ++i) {
        L.wR[i] = st[i].weight.x;
        L.wG[i] = st[i].weight.y;
        L.wB[i] = st[i].weight.z;
        L.depth[i] = st[i].depth;
    }
    if (!haveKeys) keys.fill(n, [&](int i) -> const SampleKey& { return st[i].key; });
}

/// Rough glass lanes' shadow rays, kept aside while the other lanes' passes write every lane's
/// shadow fields, then put in (writeGlassShadows).
struct GlassShadows {
    uint32_t lanes = 0;
    uint32_t light[kPacketSize];
    glm::vec3 org[kPacketSize], dir[kPacketSize], contribution[kPacketSize];
    float tfar[kPacketSize];
};

/// The dielectric lanes' splits, scalar (few lanes take it), through a one-lane result.
void shadeDielectricLanes(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n,
                          const SampleLanes& keys, const ShadeLanes& L, PacketShade& out, GlassShadows& gs) {
    const Ray16& ray = rh.ray;
    float split[kPacketSize], gu[kPacketSize] = {}, gv[kPacketSize] = {};
    float lc[kPacketSize] = {}, lu[kPacketSize] = {}, lv[kPacketSize] = {};
    ctx.sampler.get1DLanes(keys, Dim::Split, split);
    bool rough = false;
    for (int i = 0; i < n; ++i)
        rough |= L.surface[i] == 2 && L.laneHits[i].mat->roughDielectric();
    if (rough) { // (rough glass: its microfacet normals and its light samples)
        ctx.sampler.get2DLanes(keys, Dim::Gloss, gu, gv);
        ctx.sampler.get1DLanes(keys, Dim::LightChoice, lc);
        ctx.sampler.get2DLanes(keys, Dim::Light, lu, lv);
    }
    for (int i = 0; i < n; ++i) {
        if (L.surface[i] != 2) continue;
        const LaneHit& h = L.laneHits[i];
        ShadeResult d;
        d.radiance = {out.r[i], out.g[i], out.b[i]};
        d.child = d.shadow = false;
        shadeDielectric(ctx, *h.mat, {ray.dirX[i], ray.dirY[i], ray.dirZ[i]}, ray.tfar[i], h.p, h.off, h.nf,
                        h.ngf, h.front, st[i], split[i], {gu[i], gv[i]}, lc[i], {lu[i], lv[i]}, d);
        if (d.shadow) {
            gs.lanes |= 1u << i;
            gs.light[i] = d.shadowLight, gs.org[i] = d.shadowOrg, gs.dir[i] = d.shadowDir;
            gs.tfar[i] = d.shadowTfar, gs.contribution[i] = d.shadowContribution;
        }
        out.r[i] = d.radiance.x;
        out.g[i] = d.radiance.y;
        out.b[i] = d.radiance.z;
        if (!d.child) continue;
        out.child[i] = 1;
        out.childType[i] = d.childType;
        out.cox[i] = d.childOrg.x;
        out.coy[i] = d.childOrg.y;
        out.coz[i] = d.childOrg.z;
        out.cdx[i] = d.childDir.x;
        out.cdy[i] = d.childDir.y;
        out.cdz[i] = d.childDir.z;
        out.childState[i] = d.childState;
    }
}

/// Direct lighting over the lanes (vectorised): one light per lane, chosen by power, and the shadow
/// rays from the plain surface lanes.
void lightSurfaceLanes(const ShadingContext& ctx, const RayHit16& rh, int n, const SampleLanes& keys,
                       const ShadeLanes& L, PacketShade& out) {
    const LightSelection& S = ctx.lightSelection;
    if (L.lit == 0 || S.choices() == 0) return;
    LaneLightChoices c;
    chooseLaneLights(ctx, keys, n, c);
    const float *lu = c.lu, *lv = c.lv;
    const uint32_t *light = c.light, *lampOf = c.lamp;
    const uint32_t envLanes = c.environment;
    const Ray16& ray = rh.ray;
    LanesIn in{L.px,     L.py,     L.pz,     L.off, L.nx,  L.ny,  L.nz,     L.gx,  L.gy,  L.gz,
               ray.dirX, ray.dirY, ray.dirZ, L.wR,  L.wG,  L.wB,  L.kdR,    L.kdG, L.kdB, L.ksR,
               L.ksG,    L.ksB,    L.phongN, L.rfR, L.rfG, L.rfB, L.glossN, lu,    lv};
    const uint32_t all = (1u << n) - 1u; // (n <= 16)
    if (S.lights.empty() || envLanes == all) {
        // (no lamp lane: shadow stays 0 but on the environment's lanes)
    } else if (S.rectsOnly) {
        lightLanesOf<true>(L.anySpec, L.anyGloss, S, lampOf, n, in, out);
    } else {
        lightLanesOf<false>(L.anySpec, L.anyGloss, S, lampOf, n, in, out);
    }
    if (envLanes && S.environment->constant())
        lightConstantEnvironmentLanes(S, in, n, envLanes, out);
    else
        for (uint32_t m = envLanes; m; m &= m - 1)
            lightEnvironmentLane(S, in, __builtin_ctz(m), out);
    for (int i = 0; i < n; ++i) {
        out.shadow[i] &= int32_t(L.surface[i] == 1);
        out.shadowLight[i] = light[i];
    }
    if (ctx.media) {
        uint32_t shadows = 0;
        for (int i = 0; i < n; ++i)
            shadows |= uint32_t(out.shadow[i] != 0) << i;
        dimShadowLanes(*ctx.media, n, shadows, out);
    }
}

/// The plain surface lanes' glossy reflections (paper 3.3) over all lanes (vectorised, SoA): each
/// lane's lobe sample, scaled by its share where it chose between it and a diffuse bounce, then the
/// fates of all (reflectionFates).
void reflectSurfaceLanes(const ShadingContext& ctx, const Ray16& ray, const PathState* st, int n,
                         const SampleLanes& keys, const ShadeLanes& L, const float* gu, const float* gv,
                         const float* scale, PacketShade& out) {
    ReflectionLanes r;
    // The reflection's share of a lane that chose between it and a diffuse bounce (1, exactly, without
    // bounces: no branch on it inside the loop).
    alignas(64) static constexpr float kWhole[kPacketSize] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    const float* share = scale ? scale : kWhole;
    for (int i = 0; i < n; ++i) {
        GlossLane l = glossLane(L.nx[i], L.ny[i], L.nz[i], L.gx[i], L.gy[i], L.gz[i], ray.dirX[i],
                                ray.dirY[i], ray.dirZ[i], L.wR[i], L.wG[i], L.wB[i], L.rfR[i], L.rfG[i],
                                L.rfB[i], L.glossN[i], gu[i], gv[i]);
        l.r *= share[i], l.g *= share[i], l.b *= share[i];
        l.ok &= int32_t(share[i] > 0.0f);
        r.x[i] = l.x, r.y[i] = l.y, r.z[i] = l.z;
        r.r[i] = l.r, r.g[i] = l.g, r.b[i] = l.b;
        r.pdf[i] = l.pdf;
        r.ok[i] = int32_t(L.surface[i] == 1) & l.ok;
    }
    reflectionFates(ctx, st, n, keys, L, r, L.dielectric == 0, out);
}

/// The plain surface lanes' light, AO, diffuse bounces and reflections (vectorised passes).
void shadeSurfaceLanes(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n,
                       const SampleLanes& keys, const ShadeLanes& L, PacketShade& out) {
    const bool bounces = ctx.settings.diffuseBounces > 0 && L.lit > 0;
    alignas(64) float gu[kPacketSize], gv[kPacketSize];
    if (L.glossy > 0 || bounces) {
        ctx.sampler.get2DLanes(keys, Dim::Gloss, gu, gv);
    } else {
        for (int i = 0; i < kPacketSize; ++i)
            gu[i] = gv[i] = 0.0f;
    }
    lightSurfaceLanes(ctx, rh, n, keys, L, out);
    if (ctx.lightSelection.ambient && ctx.settings.aoDistance > 0.0f && L.lit > 0)
        occlusionSurfaceLanes(ctx, rh.ray, n, keys, L, out);
    DiffuseBounces diffuse;
    if (bounces) chooseDiffuseBounces(ctx, rh.ray, st, n, keys, L, gu, gv, diffuse);
    if (L.reflective > 0)
        reflectSurfaceLanes(ctx, rh.ray, st, n, keys, L, gu, gv, bounces ? diffuse.reflectScale : nullptr,
                            out);
    if (diffuse.lanes) bounceDiffuseLanes(ctx, st, keys, L, diffuse, out);
}

} // namespace

/// The rough glass lanes' shadow rays into the packet's shadow fields.
void writeGlassShadows(const GlassShadows& gs, PacketShade& out) {
    for (uint32_t m = gs.lanes; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        out.shadow[i] = 1;
        out.shadowLight[i] = gs.light[i];
        out.sox[i] = gs.org[i].x, out.soy[i] = gs.org[i].y, out.soz[i] = gs.org[i].z;
        out.sdx[i] = gs.dir[i].x, out.sdy[i] = gs.dir[i].y, out.sdz[i] = gs.dir[i].z;
        out.stf[i] = gs.tfar[i];
        out.scr[i] = gs.contribution[i].x, out.scg[i] = gs.contribution[i].y,
        out.scb[i] = gs.contribution[i].z;
    }
}

void shadePacket(const ShadingContext& ctx, const RayHit16& rh, const PathState* st, int n, PacketShade& out,
                 const SampleLanes* cameraKeys) {
    // Every lane, not n: a fixed-size fill is a few vector stores (n lanes became memset calls).
    for (int i = 0; i < kPacketSize; ++i)
        out.r[i] = out.g[i] = out.b[i] = 0.0f, out.shadow[i] = out.child[i] = 0;
    out.aoCount = 0;
    ShadeLanes L;
    gatherHits(ctx, rh, st, n, L, out);
    gatherMaterials(ctx, rh, st, n, L, out);
    SampleLanes ownKeys;
    gatherStates(st, n, cameraKeys != nullptr, L, ownKeys);
    // Sample values, one call per dimension for the packet, for the dimensions some lane uses.
    const SampleLanes& keys = cameraKeys ? *cameraKeys : ownKeys;
    assert(keys.count == n);
    GlassShadows glass;
    if (L.dielectric > 0) shadeDielectricLanes(ctx, rh, st, n, keys, L, out, glass);
    if (L.lit + L.reflective > 0) shadeSurfaceLanes(ctx, rh, st, n, keys, L, out);
    if (L.metallicRoughness > 0) shadeMetallicRoughnessLanes(ctx, rh, st, n, keys, L, out);
    if (glass.lanes) writeGlassShadows(glass, out);
}

} // namespace drt
