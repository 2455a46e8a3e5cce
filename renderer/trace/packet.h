#pragma once
#include <cstdint>

namespace drt {

constexpr int kPacketSize = 16;
constexpr uint32_t kInvalidId = 0xffffffffu;

/// Which shading component made a ray; a packet holds rays of one type only (paper 3).
enum class RayType : uint8_t { Primary = 0, Shadow = 1, Reflection = 2, Refraction = 3, Diffuse = 4, Ao = 5 };
constexpr int kRayTypeCount = 6;
/// The ray types shading makes as a path's next ray (each with its own queue).
constexpr RayType kChildTypes[] = {RayType::Reflection, RayType::Refraction, RayType::Diffuse};
inline const char* rayTypeName(RayType t) {
    static const char* names[] = {"primary", "shadow", "reflection", "refraction", "diffuse", "ao"};
    return names[int(t)];
}

/// 16 rays in SoA form. The layout is Embree's RTCRay16 (checked by static_assert where Embree
/// is included), so a packet crosses the Embree boundary without copies.
struct alignas(64) Ray16 {
    float orgX[16], orgY[16], orgZ[16], tnear[16];
    float dirX[16], dirY[16], dirZ[16], time[16];
    float tfar[16];
    uint32_t mask[16], id[16], flags[16];
};

/// Hit records of 16 rays in SoA form (Embree's RTCHit16 layout).
struct alignas(64) Hit16 {
    float ngX[16], ngY[16], ngZ[16], u[16], v[16];
    uint32_t primID[16], geomID[16], instID[16];
};

struct alignas(64) RayHit16 {
    Ray16 ray;
    Hit16 hit;
};

/// One ray and its hit (Embree's RTCRayHit layout), for the naive per-ray renderer.
struct alignas(16) RayHit1 {
    float orgX, orgY, orgZ, tnear;
    float dirX, dirY, dirZ, time;
    float tfar;
    uint32_t mask, id, flags;
    float ngX, ngY, ngZ, u, v;
    uint32_t primID, geomID, instID;
};

} // namespace drt
