#pragma once
#include <memory>
#include <string>

#include "renderer/scene/scene.h"
#include "renderer/trace/packet.h"

namespace drt {

/// How a 16-ray packet is handed to Embree: one rtcIntersect16 call, or 8-wide halves (the second
/// skipped when its lanes are empty), or Adaptive: the narrowest query that holds the packet's
/// active lanes (16, 8, 4 or 1; a packet's lanes are packed at the front). Auto picks 16 with
/// AVX-512 (where 16-wide queries are native; 1.5x the 2x8 rate on coherent rays here) and 2x8 otherwise.
/// Coherent: packets as W16 (as W8x2 where 16-wide queries are not native), and a secondary packet
/// whose 16 directions agree (a mirror's or glass's rays) is traced with the coherent flag: Embree's
/// packet traversal instead of its early switch to single rays (issue 32). The same hits as the
/// incoherent traversal but where two surfaces lie at the same distance along a ray (coplanar faces):
/// which one is reported depends on the traversal.
enum class TraceWidth { Auto, W16, W8x2, Adaptive, Coherent };

/// The Embree side of the renderer: device, BVH over the scene's meshes (moving meshes as
/// two-time-step motion-blur geometry), and the packet and single-ray queries.
/// The only place in the project that includes Embree. `robust` sets RTC_SCENE_FLAG_ROBUST
/// (watertight traversal). On by default: without it, rays aimed exactly at a closed box's corners
/// pass between its triangles (Robustness.RaysAtSharedEdgesAndVerticesHitClosedMesh); it costs
/// about 25% of the reflection-ray traversal time on the engine scene.
class Tracer {
  public:
    /// `instrumented`: every mesh is Embree user geometry (per-triangle bounds, motion-blurred
    /// bounds for moving meshes) whose callbacks run the project's own ray-triangle test, at each
    /// ray's time, and count the tests per ray type (see countAs, triangleTests). Slower; the same
    /// hits as the normal mode up to round-off at edges.
    Tracer(const Scene& scene, TraceWidth width, bool robust = true, bool instrumented = false);
    ~Tracer();
    Tracer(const Tracer&) = delete;
    Tracer& operator=(const Tracer&) = delete;

    /// Closest hits of the first `active` lanes (lanes past it are ignored).
    void intersect(RayHit16& packet, int active, bool coherent) const;
    /// Occlusion of the first `active` lanes: tfar becomes -inf where something blocks the ray.
    void occluded(Ray16& packet, int active, bool coherent) const;
    void intersect1(RayHit1& ray) const;
    /// True when something blocks the ray.
    bool occluded1(RayHit1& ray) const;

    /// Rewrites the vertex buffers of moving meshes from `scene` and rebuilds (static ones stay).
    void updateMovingGeometry(const Scene& scene);

    /// Bytes Embree holds now (its memory monitor: BVHs, the geometry buffers it was given, instances),
    /// and of that the vertex and index buffers drt handed it.
    size_t embreeBytes() const;
    size_t geometryBufferBytes() const;

    TraceWidth width() const { return width_; }
    bool instrumented() const;
    /// Instrumented mode: the ray type this thread's next queries count as, and the thread's total
    /// of ray-triangle tests per ray type so far.
    static void countAs(RayType type);
    static uint64_t triangleTests(RayType type);
    static const char* widthName(TraceWidth w);

  private:
    /// Whether a packet of `active` lanes goes to Embree as one 16-wide query.
    bool whole16(int active) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
    TraceWidth width_;
};

} // namespace drt
