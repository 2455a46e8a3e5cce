#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/integrator/shading.h"
#include "renderer/trace/packet.h"
#include "volumes/volume.h"

/// The media a packet's rays cross (volumes' transmittance along segments), for shadow rays and for
/// the rays that leave surfaces: a vectorised slab test per medium first, mediaTransmittance only
/// for the lanes that may cross a box.
namespace drt {

/// A packet's segments: origins, directions (any length) and where they end (t, possibly infinite).
struct SegmentLanes {
    const float *ox, *oy, *oz, *dx, *dy, *dz, *tfar;
};

/// The mask of lanes whose segment may cross box [lo, hi] (conservative: the box grown a little,
/// any NaN counted as a crossing).
inline uint32_t lanesMayCross(glm::vec3 lo, glm::vec3 hi, int n, const SegmentLanes& s) {
    glm::vec3 grow = (hi - lo) * 1e-4f + glm::vec3(1e-6f);
    lo -= grow, hi += grow;
    uint32_t mask = 0;
    for (int i = 0; i < n; ++i) {
        float org[3] = {s.ox[i], s.oy[i], s.oz[i]}, dir[3] = {s.dx[i], s.dy[i], s.dz[i]};
        float t0 = 0.0f, t1 = s.tfar[i];
        for (int a = 0; a < 3; ++a) {
            float inv = 1.0f / dir[a];
            float ta = (lo[a] - org[a]) * inv, tb = (hi[a] - org[a]) * inv;
            bool nan = (ta != ta) | (tb != tb);
            float tn = nan ? -INFINITY : (ta < tb ? ta : tb), tx = nan ? INFINITY : (ta < tb ? tb : ta);
            t0 = tn > t0 ? tn : t0;
            t1 = tx < t1 ? tx : t1;
        }
        mask |= uint32_t(t0 <= t1) << i;
    }
    return mask;
}

/// The transmittance t[i] of the lanes in `lanes` whose segment crosses some medium (returned as a
/// mask; the other lanes' transmittance is 1 and t is not written for them).
inline uint32_t mediaLanes(const std::vector<Volume>& media, int n, uint32_t lanes, const SegmentLanes& s,
                           float* t) {
    uint32_t cross = 0;
    for (const Volume& v : media)
        cross |= lanesMayCross(v.desc().boxMin, v.desc().boxMax, n, s);
    cross &= lanes;
    for (uint32_t m = cross; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        t[i] = mediaTransmittance(media, {s.ox[i], s.oy[i], s.oz[i]}, {s.dx[i], s.dy[i], s.dz[i]}, s.tfar[i]);
    }
    return cross;
}

/// The shadow rays of `lanes` (a bit per lane) dimmed by the media between each hit and its light
/// sample.
inline void dimShadowLanes(const std::vector<Volume>& media, int n, uint32_t lanes, PacketShade& out) {
    alignas(64) float t[kPacketSize];
    uint32_t m =
        mediaLanes(media, n, lanes, {out.sox, out.soy, out.soz, out.sdx, out.sdy, out.sdz, out.stf}, t);
    for (; m; m &= m - 1) {
        int i = __builtin_ctz(m);
        out.scr[i] *= t[i], out.scg[i] *= t[i], out.scb[i] *= t[i];
    }
}

} // namespace drt
