#include "renderer/trace/tracer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "renderer/trace/embree_scene.h"

namespace drt {

// The project's packet types must match Embree's so they cross the boundary as they are.
static_assert(sizeof(Ray16) == sizeof(RTCRay16) && offsetof(Ray16, tfar) == offsetof(RTCRay16, tfar) &&
              offsetof(Ray16, time) == offsetof(RTCRay16, time) &&
              offsetof(Ray16, flags) == offsetof(RTCRay16, flags));
static_assert(sizeof(Hit16) == sizeof(RTCHit16) && offsetof(Hit16, geomID) == offsetof(RTCHit16, geomID));
static_assert(sizeof(RayHit16) == sizeof(RTCRayHit16) &&
              offsetof(RayHit16, hit) == offsetof(RTCRayHit16, hit));
static_assert(sizeof(RayHit1) == sizeof(RTCRayHit) &&
              offsetof(RayHit1, ngX) == offsetof(RTCRayHit, hit.Ng_x) &&
              offsetof(RayHit1, geomID) == offsetof(RTCRayHit, hit.geomID));

const char* Tracer::widthName(TraceWidth w) {
    switch (w) {
    case TraceWidth::W16:
        return "16";
    case TraceWidth::W8x2:
        return "2x8";
    case TraceWidth::Adaptive:
        return "adaptive";
    case TraceWidth::Coherent:
        return "coherent";
    default:
        return "auto";
    }
}

namespace {

/// Copies lanes [off, off+8) of a 16-wide packet into an 8-wide Embree packet.
void toRay8(const Ray16& r, int off, RTCRay8& o) {
    std::memcpy(o.org_x, r.orgX + off, 32);
    std::memcpy(o.org_y, r.orgY + off, 32);
    std::memcpy(o.org_z, r.orgZ + off, 32);
    std::memcpy(o.tnear, r.tnear + off, 32);
    std::memcpy(o.dir_x, r.dirX + off, 32);
    std::memcpy(o.dir_y, r.dirY + off, 32);
    std::memcpy(o.dir_z, r.dirZ + off, 32);
    std::memcpy(o.time, r.time + off, 32);
    std::memcpy(o.tfar, r.tfar + off, 32);
    std::memcpy(o.mask, r.mask + off, 32);
    std::memcpy(o.id, r.id + off, 32);
    std::memcpy(o.flags, r.flags + off, 32);
}

/// Copies lanes [0, 4) of a 16-wide packet into a 4-wide Embree packet.
void toRay4(const Ray16& r, RTCRay4& o) {
    std::memcpy(o.org_x, r.orgX, 16);
    std::memcpy(o.org_y, r.orgY, 16);
    std::memcpy(o.org_z, r.orgZ, 16);
    std::memcpy(o.tnear, r.tnear, 16);
    std::memcpy(o.dir_x, r.dirX, 16);
    std::memcpy(o.dir_y, r.dirY, 16);
    std::memcpy(o.dir_z, r.dirZ, 16);
    std::memcpy(o.time, r.time, 16);
    std::memcpy(o.tfar, r.tfar, 16);
    std::memcpy(o.mask, r.mask, 16);
    std::memcpy(o.id, r.id, 16);
    std::memcpy(o.flags, r.flags, 16);
}

void validMask(int active, int off, int width, int* valid) {
    for (int i = 0; i < width; ++i)
        valid[i] = (off + i) < active ? -1 : 0;
}

/// Lanes [active, 16) as rays that find nothing: lane 0's origin and direction, an empty interval.
/// Where Embree emulates 16-wide queries it traces every lane regardless of the valid mask, and a
/// stale or unset lane (NaN) would be traced, or trip its own assertion.
void quietLanesPast(Ray16& r, int active) {
    for (int i = active; i < kPacketSize; ++i) {
        r.orgX[i] = r.orgX[0], r.orgY[i] = r.orgY[0], r.orgZ[i] = r.orgZ[0];
        r.dirX[i] = r.dirX[0], r.dirY[i] = r.dirY[0], r.dirZ[i] = r.dirZ[0];
        r.tnear[i] = 0.0f;
        r.tfar[i] = -INFINITY;
        r.time[i] = r.time[0];
    }
}

} // namespace

bool Tracer::whole16(int active) const {
    // (Coherent: 16 wide only where native; Embree's emulated 16-wide query is slower than 2x8.)
    return width_ == TraceWidth::W16 || (width_ == TraceWidth::Coherent && impl_->native16) ||
           (width_ == TraceWidth::Adaptive && active > 8);
}

void Tracer::intersect(RayHit16& p, int active, bool coherent) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    for (int i = 0; i < kPacketSize; ++i) {
        p.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        p.hit.instID[i] = RTC_INVALID_GEOMETRY_ID;
    }
    if (whole16(active)) {
        alignas(64) int valid[16];
        validMask(active, 0, 16, valid);
        if (!impl_->native16 && active < kPacketSize) quietLanesPast(p.ray, active);
        rtcIntersect16(valid, impl_->scene, &ctx, reinterpret_cast<RTCRayHit16*>(&p));
        if (impl_->hasInstances) impl_->placeHits(p.hit, p.ray.time, active);
        return;
    }
    if (width_ == TraceWidth::Adaptive && active <= 4) {
        // One ray as a single-ray query, up to four as a 4-wide one.
        if (active == 1) {
            RayHit1 r;
            r.orgX = p.ray.orgX[0];
            r.orgY = p.ray.orgY[0];
            r.orgZ = p.ray.orgZ[0];
            r.tnear = p.ray.tnear[0];
            r.dirX = p.ray.dirX[0];
            r.dirY = p.ray.dirY[0];
            r.dirZ = p.ray.dirZ[0];
            r.time = p.ray.time[0];
            r.tfar = p.ray.tfar[0];
            r.mask = p.ray.mask[0];
            r.id = p.ray.id[0];
            r.flags = p.ray.flags[0];
            r.geomID = RTC_INVALID_GEOMETRY_ID;
            r.instID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(impl_->scene, &ctx, reinterpret_cast<RTCRayHit*>(&r));
            p.ray.tfar[0] = r.tfar;
            p.hit.ngX[0] = r.ngX;
            p.hit.ngY[0] = r.ngY;
            p.hit.ngZ[0] = r.ngZ;
            p.hit.u[0] = r.u;
            p.hit.v[0] = r.v;
            p.hit.primID[0] = r.primID;
            p.hit.geomID[0] = r.geomID;
            p.hit.instID[0] = r.instID;
            if (impl_->hasInstances) impl_->placeHits(p.hit, p.ray.time, 1);
            return;
        }
        alignas(16) int valid[4];
        validMask(active, 0, 4, valid);
        alignas(16) RTCRayHit4 h;
        toRay4(p.ray, h.ray);
        for (int i = 0; i < 4; ++i) {
            h.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            h.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect4(valid, impl_->scene, &ctx, &h);
        std::memcpy(p.ray.tfar, h.ray.tfar, 16);
        std::memcpy(p.hit.ngX, h.hit.Ng_x, 16);
        std::memcpy(p.hit.ngY, h.hit.Ng_y, 16);
        std::memcpy(p.hit.ngZ, h.hit.Ng_z, 16);
        std::memcpy(p.hit.u, h.hit.u, 16);
        std::memcpy(p.hit.v, h.hit.v, 16);
        std::memcpy(p.hit.primID, h.hit.primID, 16);
        std::memcpy(p.hit.geomID, h.hit.geomID, 16);
        std::memcpy(p.hit.instID, h.hit.instID[0], 16);
        if (impl_->hasInstances) impl_->placeHits(p.hit, p.ray.time, active);
        return;
    }
    for (int off = 0; off < active; off += 8) {
        alignas(32) int valid[8];
        validMask(active, off, 8, valid);
        alignas(32) RTCRayHit8 h;
        toRay8(p.ray, off, h.ray);
        for (int i = 0; i < 8; ++i) {
            h.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            h.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect8(valid, impl_->scene, &ctx, &h);
        std::memcpy(p.ray.tfar + off, h.ray.tfar, 32);
        std::memcpy(p.hit.ngX + off, h.hit.Ng_x, 32);
        std::memcpy(p.hit.ngY + off, h.hit.Ng_y, 32);
        std::memcpy(p.hit.ngZ + off, h.hit.Ng_z, 32);
        std::memcpy(p.hit.u + off, h.hit.u, 32);
        std::memcpy(p.hit.v + off, h.hit.v, 32);
        std::memcpy(p.hit.primID + off, h.hit.primID, 32);
        std::memcpy(p.hit.geomID + off, h.hit.geomID, 32);
        std::memcpy(p.hit.instID + off, h.hit.instID[0], 32);
    }
    if (impl_->hasInstances) impl_->placeHits(p.hit, p.ray.time, active);
}

void Tracer::occluded(Ray16& r, int active, bool coherent) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    if (whole16(active)) {
        alignas(64) int valid[16];
        validMask(active, 0, 16, valid);
        if (!impl_->native16 && active < kPacketSize) quietLanesPast(r, active);
        rtcOccluded16(valid, impl_->scene, &ctx, reinterpret_cast<RTCRay16*>(&r));
        return;
    }
    if (width_ == TraceWidth::Adaptive && active <= 4) {
        alignas(16) int valid[4];
        validMask(active, 0, 4, valid);
        alignas(16) RTCRay4 o;
        toRay4(r, o);
        rtcOccluded4(valid, impl_->scene, &ctx, &o);
        std::memcpy(r.tfar, o.tfar, 16);
        return;
    }
    for (int off = 0; off < active; off += 8) {
        alignas(32) int valid[8];
        validMask(active, off, 8, valid);
        alignas(32) RTCRay8 o;
        toRay8(r, off, o);
        rtcOccluded8(valid, impl_->scene, &ctx, &o);
        std::memcpy(r.tfar + off, o.tfar, 32);
    }
}

void Tracer::intersect1(RayHit1& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    r.geomID = RTC_INVALID_GEOMETRY_ID;
    r.instID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, reinterpret_cast<RTCRayHit*>(&r));
    if (impl_->hasInstances) impl_->placeHit(r);
}

bool Tracer::occluded1(RayHit1& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(impl_->scene, &ctx, reinterpret_cast<RTCRay*>(&r));
    return r.tfar == -INFINITY;
}

} // namespace drt
