#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/film/film.h"
#include "renderer/film/image.h"
#include "renderer/integrator/settings.h"
#include "renderer/integrator/stats.h"
#include "renderer/progressive.h"
#include "renderer/scene/camera.h"
#include "renderer/scene/scene.h"
#include "renderer/trace/packet.h"
#include "renderer/trace/tracer.h"
#include "renderer/traversal.h"
#include "sampling/registry.h"
#include "sampling/sampler.h"
#include "volumes/sky.h"
#include "volumes/volume.h"

/// The render core's facade: a scene made ready to render (scene/ -> trace/), and renders through
/// either integrator (integrator/packet or integrator/naive, on the kernels/ formulas) into the film
/// (film/). docs/architecture.md draws the stages.
namespace drt {

class EnvironmentLight;
struct LightSelection;

/// A scene made ready to render: light geometry added, Embree BVH built. Renders with either the
/// packet scheduler or the naive per-ray twin, from the same sample values.
class Renderer {
  public:
    /// `instrumented`: count ray-triangle tests per ray type (Tracer's instrumented mode; slower).
    Renderer(Scene scene, TraceWidth width = TraceWidth::Auto, bool instrumented = false);
    ~Renderer();
    Image render(const RenderSettings& settings, RenderStats* stats = nullptr,
                 struct Aovs* aovs = nullptr) const;
    /// The same render, its pixels accumulated into `acc` instead of returned.
    void renderInto(const RenderSettings& settings, const Accumulation& acc,
                    RenderStats* stats = nullptr) const;
    /// Poses the scene at an animation frame: only the moving meshes are rewritten and refitted.
    void setFrame(float frame);
    /// Lets the caller change camera settings between frames (aperture, focus, shutter).
    CameraDesc& camera() { return scene_.camera; }
    /// The materials shading reads (the viewer edits exponents between frames; geometry stays).
    std::vector<Material>& materials() { return scene_.materials; }
    /// Depth along the view direction of the surface seen through film position `film` (pixels)
    /// of a width x height image, through the lens centre; negative when the ray misses.
    float depthAt(glm::vec2 film, int width, int height) const;
    const Scene& scene() const { return scene_; }
    const Tracer& tracer() const { return *tracer_; }
    double buildSeconds() const { return buildSeconds_; }

  private:
    struct Frame;  // what every tile of one render shares (renderer.cpp)
    struct Totals; // the tiles' counters, merged as each tile ends
    void renderTiles(const RenderSettings& settings, RenderStats* stats, Aovs* aovs, Image* img,
                     const Accumulation* acc) const;
    void renderTile(const Frame& frame, int tile, Totals& totals) const;
    /// The lights a render samples (the environment's light carried by AO rays when rs asks for AO).
    LightSelection lightsFor(const RenderSettings& rs) const;
    Scene scene_;
    std::unique_ptr<Tracer> tracer_;
    std::vector<Volume> volumes_;   // the scene's media, made once (noise fields)
    std::unique_ptr<SkyModel> sky_; // the analytic sky (aerial perspective of primary hits)
    std::unique_ptr<EnvironmentLight> environmentLight_; // null: the environment lights nothing
    std::vector<MarchLight> marchLights_;                // the lights as the volume march sees them
    float shutterDiameter_ = 0.0f; // of the posed scene over its shutter (light selection)
    double buildSeconds_ = 0.0;
};

} // namespace drt
