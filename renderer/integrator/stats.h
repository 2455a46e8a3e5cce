#pragma once
#include <array>
#include <cstdint>

#include "renderer/trace/packet.h"

namespace drt {

/// Counters of one render, summed over threads. Thread-seconds are measured with the TSC: always
/// in packet mode, per single ray in naive mode only with timeRayTypes; only a random 1 in
/// timingStride of the queries (and of the packets shaded) are timed and the sums scaled by their
/// counts (a TSC read costs ~20 ns on some VMs: a few percent of a frame if taken around every packet).
struct RenderStats {
    std::array<uint64_t, kRayTypeCount> rays{};
    std::array<uint64_t, kRayTypeCount> packets{};
    std::array<uint64_t, kRayTypeCount> activeLanes{};   // sum of active lanes over packets
    std::array<uint64_t, kRayTypeCount> triangleTests{}; // ray-triangle tests (instrumented renderers only)
    std::array<double, kRayTypeCount> traceSeconds{};    // thread-seconds inside Embree per ray type
    std::array<uint64_t, kRayTypeCount> timedQueries{};  // queries that were timed (the rest are estimated)
    double shadeSeconds = 0.0;                           // thread-seconds shading packets (packet mode)
    double tileSeconds = 0.0;      // thread-seconds in tiles: Embree + shading + scheduling
    double renderSeconds = 0.0;    // wall-clock seconds of the render
    uint64_t nonfiniteSamples = 0; // samples whose radiance was NaN or Inf (written as black)
    uint64_t volumeRays = 0;       // volume marches (one per primary packet; one per ray in naive mode)
    uint64_t volumeSteps = 0;      // density lookups of those marches
    double volumeSeconds = 0.0;    // thread-seconds marching (packet mode; with its shadow packets)
    bool timed = false;            // traceSeconds were measured
    uint64_t totalRays() const {
        uint64_t n = 0;
        for (uint64_t r : rays)
            n += r;
        return n;
    }
    double embreeSeconds() const {
        double s = 0.0;
        for (double t : traceSeconds)
            s += t;
        return s;
    }
};

/// TSC cycles of one kind of work (a ray type's queries, shading, marching) measured on some of its
/// occurrences: the estimate scales the measured cycles by all occurrences over the timed ones.
struct SampledCycles {
    /// Longer than any packet's work: an interval past it was cut by the system (the thread was
    /// descheduled, the VM paused), and one such sample, scaled up, would swamp the estimate.
    static constexpr uint64_t kInterrupted = 2'000'000;
    uint64_t cycles = 0, timed = 0, count = 0;
    void add(bool isTimed, uint64_t c) {
        count += 1;
        if (isTimed && c < kInterrupted) timed += 1, cycles += c;
    }
    void operator+=(const SampledCycles& o) { cycles += o.cycles, timed += o.timed, count += o.count; }
    double estimate() const { return timed ? double(cycles) * double(count) / double(timed) : 0.0; }
};

} // namespace drt
