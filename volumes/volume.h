#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace drt {

/// The kinds of participating medium a scene can hold.
enum class VolumeType : uint8_t {
    Homogeneous, // constant density in its box (the test case)
    Smoke,       // an ellipsoid filling the box with a smooth edge, perturbed by the noise field
    Mist,        // a layer that thins out with height from the box's floor, perturbed by the noise field
};

/// A medium in an axis-aligned box: extinction sigmaT times a density in [0, 1], single-scattering
/// albedo, and for smoke and mist a periodic noise vector field that displaces where the base
/// density is read, drifting with time so the medium moves.
struct VolumeDesc {
    VolumeType type = VolumeType::Homogeneous;
    glm::vec3 boxMin{-1.0f}, boxMax{1.0f};
    float sigmaT = 1.0f;               // extinction per unit length at density 1
    glm::vec3 albedo{0.8f};            // scattering / extinction
    float noise = 0.35f;               // displacement amplitude, as a fraction of the box's smallest side
    float noiseScale = 3.0f;           // noise periods across the box's largest side
    glm::vec3 drift{0.0f, 0.3f, 0.0f}; // noise-space motion per second
    float falloff =
        0.5f; // Smoke: soft edge, fraction of the radius; Mist: height scale, fraction of box height
    float steps = 200.0f; // march steps across the box diagonal
    uint32_t seed = 1;    // of the noise field
};

/// A volume primitive: its density at a point and time, and its box. The noise field is made once,
/// deterministically from the seed, as a tiled periodic 32^3 texture of vectors.
class Volume {
  public:
    explicit Volume(const VolumeDesc& desc);
    const VolumeDesc& desc() const { return desc_; }
    /// Density in [0, 1] at p at `seconds` into the animation (extinction = sigmaT * density).
    float density(glm::vec3 p, float seconds) const;
    /// The density without the noise (what light attenuation toward the lights integrates).
    float baseDensity(glm::vec3 p) const;
    /// The ray's parameter interval inside the box (false when it misses or the box is behind).
    bool clip(glm::vec3 org, glm::vec3 dir, float& t0, float& t1) const;
    /// The march step length.
    float step() const { return step_; }
    /// Optical depth of the base density along p + w s, s in [a, b] (inside the box): exact for
    /// homogeneous media and mist (analytic in depth and light angle), a 4-point quadrature for smoke.
    float baseOpticalDepth(glm::vec3 p, glm::vec3 w, float a, float b) const;

  private:
    glm::vec3 noiseAt(glm::vec3 q) const;
    VolumeDesc desc_;
    float step_;
    static constexpr int kNoiseSize = 32;
    std::vector<glm::vec3> noise_;
};

/// A light as the march sees it: a point (or, with `distant`, a direction toward the light) and
/// the radiant intensity (W/sr) or irradiance (W/m^2, distant) arriving unattenuated.
struct MarchLight {
    glm::vec3 position;     // point lights: where; distant: unit direction toward the light
    glm::vec3 normal{0.0f}; // the direction it shines (rectangles and spots)
    glm::vec3 intensity;
    bool distant = false;
    bool lambert = false;                      // cosine emitter (a rectangle seen from afar)
    float spotScale = 0.0f, spotOffset = 1.0f; // emission = clamp(cos * scale + offset, 0, 1)^2 otherwise
};

/// Geometry's shadow on the medium: for each light, visibility at kVisibilityPoints evenly spaced
/// points of the marched interval (1 lit, 0 shadowed), interpolated between them.
constexpr int kVisibilityPoints = 16;

/// The outcome of marching one ray through the scene's volumes: transmittance and in-scattered
/// radiance from the ray's origin to each step boundary, so any distance along it can be looked up.
struct March {
    float t0 = 0.0f, dt = 0.0f;
    std::vector<float> transmittance; // at t0 + k dt, k = 0..steps (1 at k = 0)
    std::vector<glm::vec3> scattered; // in-scattered radiance accumulated up to the same boundaries
    int stepsTaken = 0;               // density lookups (early termination stops sooner)
    /// Transmittance and in-scattered radiance between the origin and distance t.
    void at(float t, float& T, glm::vec3& S) const;
    bool empty() const { return transmittance.empty(); }
};

/// The parameter interval [t0, t1] of the ray inside the union of the volumes' boxes, cut at tMax.
bool marchInterval(const std::vector<Volume>& volumes, glm::vec3 org, glm::vec3 dir, float tMax, float& t0,
                   float& t1);

/// Whether a ray from `apex` with its direction inside the pyramid of the four edge directions
/// `edges` (in order around it) can meet some volume's box. Conservative: false only when every box,
/// grown by a margin against round-off, lies outside one of the pyramid's side planes, so that no
/// such ray's marchInterval finds it (a tile's volume rays are skipped on that answer).
bool pyramidMayMeetVolumes(const std::vector<Volume>& volumes, glm::vec3 apex, const glm::vec3 (&edges)[4]);

/// Marches the ray through the volumes over [t0, t1] (from marchInterval) with the smallest of
/// their steps, each step's sample placed `jitter` in [0, 1) into it: single scattering of
/// `lights` (isotropic phase function), attenuated toward each light by the base density
/// (Volume::baseOpticalDepth to the box's edge) and by `visibility` (lights x kVisibilityPoints, or
/// empty: all lit). Stops when the transmittance falls below 1e-6. `stepScale` < 1 marches finer.
March marchVolumes(const std::vector<Volume>& volumes, glm::vec3 org, glm::vec3 dir, float t0, float t1,
                   float seconds, float jitter, const std::vector<MarchLight>& lights,
                   const float* visibility, float stepScale = 1.0f);

/// Transmittance of the media along org + dir t, t in [0, tMax] (dir of any length, tMax may be
/// infinite): exp of minus the base densities' optical depth (Volume::baseOpticalDepth over each box
/// the segment crosses), what a shadow ray from a surface lets through (as the march attenuates
/// light toward its lights). 1 when no box is crossed.
float mediaTransmittance(const std::vector<Volume>& volumes, glm::vec3 org, glm::vec3 dir, float tMax);

/// The distances along the ray at which marchVolumes reads visibility (kVisibilityPoints of them).
void visibilityPoints(float t0, float t1, float* t);

} // namespace drt
