#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <memory>

#include "renderer/film/filter.h"
#include "renderer/scene/mesh.h"
#include "renderer/scene/texture.h"
#include "volumes/sky.h"
#include "volumes/volume.h"

namespace drt {

/// Surface description: Phong diffuse + highlight, Schlick-weighted glossy reflection, or a
/// dielectric with Beer's-law absorption. Only what the scenes use; no general BSDF.
/// GGX roughness (alpha) below which a metallic-roughness surface reflects as a mirror.
constexpr float kMirrorAlpha = 1e-3f;

struct Material {
    std::string name;
    glm::vec3 diffuse{0.0f};     // Lambertian albedo
    glm::vec3 specular{0.0f};    // Phong highlight coefficient (lit by the light samples)
    float phongExponent = 32.0f; // exponent of the highlight
    glm::vec3 reflect{0.0f};     // normal-incidence reflectance R0 of the reflection ray
    float glossExponent = 0.0f;  // Phong-lobe exponent of the reflection; 0 = perfect mirror
    bool dielectric = false;     // glass: reflect/refract split, no light sampling
    float ior = 1.5f;            // index of refraction (dielectric)
    glm::vec3 absorption{0.0f};  // Beer's-law coefficient per unit length inside (dielectric)
    glm::vec3 emission{0.0f};    // emitted radiance from the front face
    // Textures (glTF): the base colour texture scales diffuse, and for metals the reflectance,
    // which shading recomputes from baseColor and metallic; the emissive one scales emission.
    TextureRef baseColorTexture, emissiveTexture;
    TextureRef metallicRoughnessTexture; // glTF: scales roughness (green) and metallic (blue)
    TextureRef normalTexture;            // glTF: a tangent-space normal map (linear)
    float normalScale = 1.0f;            // its x and y scale
    bool vertexColors = false;           // its mesh's colours scale the base colour (glTF COLOR_0)
    float baseAlpha = 1.0f;              // the base colour's alpha (glTF baseColorFactor[3])
    float alphaCutoff = -1.0f;           // >= 0: a cut-out where alpha (baseAlpha x texture) is below it
    bool alphaBlend = false;             // glTF BLEND: a ray meets the surface with probability alpha
    glm::vec3 baseColor{1.0f};
    float metallic = 0.0f;
    float dielectricReflect = 0.04f; // the non-metal part's R0 (glTF: 4% times KHR_materials_specular)
    // glTF's metallic-roughness model (renderer/kernels/pbr.h) instead of Phong + gloss: GGX of
    // alpha = roughness^2 with diffuse = base (1 - metallic), reflect = mix(dielectricReflect, base,
    // metallic); dielectricGrazing is the non-metal part's reflectance at grazing.
    bool metallicRoughness = false;
    float roughness = 0.5f;
    float dielectricGrazing = 1.0f;
    float glassRoughness = 0.0f; // a dielectric's microfacet roughness (glTF: the material's roughness)
    // Blender's Principled BSDF (before Blender 4.0), for files Blender exported: the specular layer adds
    // to a diffuse that keeps all its light, where glTF's fresnel_mix leaves the diffuse 1 - F.
    bool additiveSpecular = false;

    bool reflects() const { return reflect.x > 0.0f || reflect.y > 0.0f || reflect.z > 0.0f; }
    bool glossy() const {
        return reflects() &&
               (metallicRoughness ? roughness * roughness >= kMirrorAlpha : glossExponent > 0.0f);
    }
    /// A dielectric of glassRoughness (GGX alpha = its square) at least kMirrorAlpha: rough glass.
    bool roughDielectric() const { return dielectric && glassRoughness * glassRoughness >= kMirrorAlpha; }
    bool textured() const {
        return baseColorTexture.used() || emissiveTexture.used() || metallicRoughnessTexture.used() ||
               vertexColors;
    }
};

/// Makes m a metallic-roughness material from its baseColor, metallic and roughness: the diffuse
/// and reflect colours of the model, the non-metal part's reflectances 0.04 and 1 times
/// specularFactor (KHR_materials_specular), no Phong highlight or lobe. (A non-metal of specularFactor
/// 0 is the model's Lambertian exactly: it stays a plain diffuse material.)
void setMetallicRoughness(Material& m, float specularFactor);

/// One key of the camera path: every camera setting that can change between frames.
struct CameraKey {
    float frame;
    glm::vec3 position, target, up;
    float fovY, aperture, focusDistance;
};

/// The kinds of light a scene can hold (what glTF's KHR_lights_punctual and the JSON format name).
enum class LightType : uint8_t {
    Rect,    // rectangular Lambertian emitter (size 0: a point with cosine falloff)
    Point,   // isotropic point
    Spot,    // point with a cone: full inside spotInner, none outside spotOuter
    Distant, // parallel light from direction -normal (a sun), with an angular diameter
};

/// A light. `normal` is the direction it shines (for a rectangle, the side it faces; its edges
/// follow Frame::aroundDirection(normal)). `intensity` is in drt's radiometric units (W, m):
/// - Rect: radiant intensity along the normal, W/sr (radiance = intensity / area);
/// - Point, Spot: radiant intensity, W/sr (a spot's along its axis);
/// - Distant: irradiance on a surface facing it, W/m^2.
struct Light {
    LightType type = LightType::Rect;
    glm::vec3 center{0.0f};
    glm::vec3 normal{0.0f, -1.0f, 0.0f}; // unit
    glm::vec2 size{1.0f};                // Rect: side lengths along the frame's u and v
    glm::vec3 intensity{1.0f};
    float spotInner = 0.0f; // Spot: cone half-angles, radians (inner <= outer)
    float spotOuter = 0.7853982f;
    float angularDiameter = 0.0f; // Distant: apparent size, radians (0: hard shadows)
    bool visible = true;          // Rect: adds an emitting quad to the scene (when the area is non-zero)

    glm::vec3 edgeU() const;
    glm::vec3 edgeV() const;
    float area() const { return type == LightType::Rect ? size.x * size.y : 0.0f; }
    /// Emitted power, W (what light selection weighs the lights by); `sceneRadius` sizes a distant
    /// light's footprint. In double: a sun over a 1e20 ground has power beyond float's range.
    double power(double sceneRadius) const;
};

/// The spot cone's attenuation at cos(angle off the axis) = c, as KHR_lights_punctual gives it:
/// 0 outside the outer cone, 1 inside the inner one, the square of a linear ramp in c between.
struct SpotRamp {
    float scale, offset; // attenuation = clamp(c * scale + offset, 0, 1)^2
    static SpotRamp of(float inner, float outer);
};

/// Photometric to drt's radiometric units at the 683 lm/W of KHR_lights_punctual and Blender's
/// importer: candela to W/sr (point, spot), lux to W/m^2 (directional).
constexpr float kLumensPerWatt = 683.0f;
/// The angular diameter a glTF directional light gets (the sun's, 0.53 degrees; glTF has no field).
constexpr float kGltfSunAngularDiameter = 0.00925f;
/// A glTF file's environment: Blender's default world colour (linear 0.0509, which lights the
/// scene in Cycles as here; glTF itself says nothing about the world).
constexpr glm::vec3 kGltfWorldColor{0.050876f, 0.050876f, 0.050876f};
/// A glTF file's diffuse bounces: Cycles' default (Light Paths, Max Bounces, Diffuse 4), so that a
/// Blender export is lit as Cycles lights it.
constexpr int kGltfDiffuseBounces = 4;
/// The most diffuse bounces a render may ask for.
constexpr int kMaxDiffuseBounces = 64;

/// Camera description. `aperture` is the lens diameter (0 = pinhole); rays focus on the plane at
/// `focusDistance` along the view direction. Ray times cover [shutterOpen, shutterClose] in [0,1].
struct CameraDesc {
    glm::vec3 position{0.0f, 0.0f, 5.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovY = 40.0f; // vertical field of view in degrees
    float aperture = 0.0f;
    float focusDistance = 5.0f;
    float shutterOpen = 0.0f;
    float shutterClose = 1.0f;
    float exposure = 0.0f;       // EV applied to 8-bit outputs (see Display in image.h)
    std::vector<CameraKey> path; // camera path keys (empty: fixed camera)
};

/// The camera on its path at `frame`: position, target, up, field of view and lens from the keys
/// (linear between keys, held past the ends); the camera itself when it has no path.
CameraDesc cameraAt(const CameraDesc& camera, float frame);

/// Frame count, rate and shutter of an animation (frames = 0: a still scene).
struct AnimationDesc {
    int frames = 0;
    float fps = 24.0f;
    float shutter = 0.5f; // shutter open time as a fraction of the frame interval
};

/// Radiance arriving from outside the scene: a constant colour or a lat-long map. Rays that leave
/// the scene see the prefiltered map; surfaces are lit by the full one (an environment light)
/// unless `lights` is false.
struct Environment {
    glm::vec3 color{0.0f};
    std::string mapPath; // empty: constant colour
    float intensity = 1.0f;
    bool lights = true;              // "environment": {"lights"}: it lights surfaces
    int mapWidth = 0, mapHeight = 0; // prefiltered map, filled by loadEnvironmentMap()
    std::vector<glm::vec3> map;
    int lightWidth = 0, lightHeight = 0; // the map at full resolution (at most 2048 wide): lighting's
    std::vector<glm::vec3> lightMap;
};

/// Everything a render needs, independent of Embree.
struct Scene {
    std::string source;                // file it came from, for messages
    std::vector<std::string> warnings; // what a loader noticed but did not refuse (apps print them)
    CameraDesc camera;
    std::vector<Material> materials;
    std::vector<Mesh> meshes;
    std::vector<Prototype> prototypes; // meshes placed by instances (their meshes are `instanced`)
    std::vector<Instance> instances;
    std::vector<Light> lights;
    Environment environment;
    AnimationDesc animation;
    std::shared_ptr<TextureSet> textures; // images the materials' TextureRefs index (null: none)
    std::vector<VolumeDesc> volumes;      // participating media (primary rays march them)
    bool hasSky = false;                  // environment is the analytic sky (and the sun a light)
    SkyDesc sky;
    int skySunLight = -1;                // the light applySky added for the sun (-1: none)
    float frame = 0.0f;                  // the frame setFrame posed (volumes drift with its time)
    FilterKind filter = FilterKind::Box; // "render": {"filter"} (a render's settings may replace it)
    int diffuseBounces = 0;              // "render": {"diffuse_bounces"} (glTF files: kGltfDiffuseBounces)

    /// Seconds into the animation at the middle of the current frame's shutter (volume motion).
    float seconds() const { return (frame + 0.5f * animation.shutter) / animation.fps; }

    /// Poses animated meshes and the camera at `frame`: positions at the frame (shutter open) and
    /// at frame + shutter (close), so Embree's motion blur covers the shutter.
    void setFrame(float frame);
    /// Axis-aligned bounds of all geometry at shutter open.
    void bounds(glm::vec3& lo, glm::vec3& hi) const;
    /// Triangles placed directly (moving or still); instances' triangles are instancedTriangleCount's.
    size_t triangleCount(bool moving) const;
    /// Triangles the instances place (each prototype's triangles once per instance) and the
    /// prototypes' own triangles (stored once).
    size_t instancedTriangleCount() const;
    size_t prototypeTriangleCount() const;
    /// Bytes of the scene's own copy of its geometry: what shading reads per vertex and triangle
    /// (positions, normals, texture coordinates, tangents, colours, triangles, motion steps) and, apart,
    /// the corner-normal cache (3 normals a triangle) and the instances' records.
    struct Memory {
        size_t vertexBytes = 0, cornerNormalBytes = 0, instanceBytes = 0;
    };
    Memory memory() const;
    /// Object-space bounds of prototype p (empty box: lo > hi).
    void prototypeBounds(uint32_t p, glm::vec3& lo, glm::vec3& hi) const;
    /// Adds a prototype of `meshes` (moved from the list, marked instanced) and returns its index.
    uint32_t addPrototype(const std::string& name, std::vector<Mesh> parts);
    /// Places prototype p by `world` (with the world box of its placed vertices) and returns the
    /// instance's index.
    uint32_t addInstance(uint32_t prototype, const glm::mat4& world);
    /// Poses the moving instances over the shutter [open, close] (frames): their motion steps,
    /// placement at open and bounds.
    void poseInstances(float open, float close);
    /// Every instance's prototype copied into world space as placed meshes (the instances and
    /// prototypes removed; the prototypes' meshes stay, unplaced): the same surfaces without instancing.
    void flattenInstances();
    /// Adds the emitting quads of visible area lights as meshes (done once, before building).
    void addLightGeometry();
    /// Names of the features the scene uses (moving_geometry, thin_lens, area_lights, ...).
    std::vector<std::string> features() const;
};

/// Grows [lo, hi] by the world boxes of the scene's instances; and by one object box placed by
/// `world` (its eight corners).
void instanceBounds(const Scene& scene, glm::vec3& lo, glm::vec3& hi);
void placedBounds(const glm::vec3& lo, const glm::vec3& hi, const glm::mat4& world, glm::vec3& outLo,
                  glm::vec3& outHi);

/// Loads a scene from the project's JSON format or, for .gltf/.glb, a glTF 2.0 file with a
/// camera framing its bounds and a default area light. Throws drt::Error naming the file.
Scene loadScene(const std::string& path);
Scene loadJsonScene(const std::string& path);
/// `textures`: the set its images are added to (a new one when null), for glTF files merged into
/// a JSON scene.
Scene loadGltfScene(const std::string& path, std::shared_ptr<TextureSet> textures = nullptr);

/// The triangles of a glTF primitive's vertex indices in mode 4 (list), 5 (strip: every triangle
/// keeps the first one's winding) or 6 (fan around the first vertex); repeated-index triangles dropped.
std::vector<glm::uvec3> assembleTriangles(int mode, const std::vector<uint32_t>& indices);

/// A world matrix from translation, rotation and scale.
glm::mat4 composeTransform(glm::vec3 translate, glm::quat rotate, glm::vec3 scale);
/// The animation's world matrix at `frame`, clamped to its first and last keys. Between keys the
/// translation and scale interpolate linearly and the rotation along the shortest arc (slerp).
glm::mat4 evaluateAnimation(const std::vector<MatrixKey>& keys, float frame);
/// Total rotation angle (radians) of the animation over frames [from, to].
float animationTurn(const std::vector<MatrixKey>& keys, float from, float to);
/// Largest rotation between two motion time steps, and the most steps between open and close.
constexpr float kMaxStepTurn = 0.1745329f; // 10 degrees
constexpr size_t kMaxInnerSteps = 63;

/// Makes the scene's sky: the environment becomes a lat-long map of the analytic sky and the sun,
/// when above the horizon, a distant light (0.53 degrees). Done by loadScene when the file asks.
void applySky(Scene& scene);

/// Reads and prefilters the environment's lat-long map (OpenImageIO), if it names one.
void loadEnvironmentMap(Environment& env, const std::string& baseDir);
/// Radiance from the environment in direction d (unit).
glm::vec3 environmentRadiance(const Environment& env, glm::vec3 d);

} // namespace drt
