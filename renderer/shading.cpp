#include "renderer/shading.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sampling/warps.h"

namespace drt {

namespace {

constexpr float kOffsetUlps = 8.0f;
constexpr float kOffsetAbsolute = 1e-6f;
constexpr float kMinWeight = 1e-5f;

float maxComponent(glm::vec3 v) { return std::max(v.x, std::max(v.y, v.z)); }

glm::vec3 schlick3(float cosTheta, glm::vec3 r0) {
    return {schlick(cosTheta, r0.x), schlick(cosTheta, r0.y), schlick(cosTheta, r0.z)};
}

glm::vec3 lerpPoint(glm::vec3 a, glm::vec3 b, float t) { return a * (1.0f - t) + b * t; }

} // namespace

glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n) {
    // One ulp of the largest coordinate: its exponent, less the 23 mantissa bits (read off the bits).
    float m = maxComponent(glm::abs(p));
    uint32_t bits;
    std::memcpy(&bits, &m, 4);
    uint32_t exponent = (bits >> 23) & 0xffu;
    float ulp = 0.0f;
    if (exponent > 23) {
        uint32_t ub = (exponent - 23) << 23;
        std::memcpy(&ulp, &ub, 4);
    }
    return p + n * (kOffsetUlps * ulp + kOffsetAbsolute);
}

LightSelection::LightSelection(const std::vector<RectLight>& lights) {
    // Power of a one-sided Lambertian emitter is pi times its intensity along the normal: the
    // luminance of the intensity is proportional to it.
    double total = 0;
    std::vector<double> power;
    for (const RectLight& l : lights) {
        double p = std::max(0.0, 0.2126 * l.intensity.x + 0.7152 * l.intensity.y + 0.0722 * l.intensity.z);
        power.push_back(p);
        total += p;
    }
    double acc = 0;
    for (size_t i = 0; i < power.size(); ++i) {
        // Equal chances when no light has power (the estimate is zero anyway).
        double p = total > 0 ? power[i] / total : 1.0 / double(power.size());
        acc += p;
        pdf.push_back(float(p));
        cdf.push_back(i + 1 == power.size() ? 1.0f : float(acc));
    }
}

LaneSamples drawLaneSamples(const Sampler& sampler, const SampleKey& key) {
    return {sampler.get2D(key, Dim::Light), sampler.get2D(key, Dim::Gloss), sampler.get1D(key, Dim::LightChoice),
            sampler.get1D(key, Dim::Split)};
}

void shade(const ShadingContext& ctx, glm::vec3 dir, float time, float t, uint32_t geomID,
           uint32_t primID, float u, float v, const PathState& st, const LaneSamples& smp, ShadeResult& out) {
    out.radiance = glm::vec3(0.0f);
    out.shadow = false;
    out.child = false;
    const Scene& scene = ctx.scene;
    if (geomID == kInvalidId) {
        out.radiance = st.weight * environmentRadiance(scene.environment, dir);
        return;
    }
    // Hit point and normals from the triangle at the ray's time (p = v0 + u e1 + v e2 keeps the
    // point on the plane to within an ulp, even far from the origin).
    const Mesh& mesh = scene.meshes[geomID];
    const glm::uvec3 tri = mesh.triangles[primID];
    glm::vec3 p0 = mesh.positions[tri.x], p1 = mesh.positions[tri.y], p2 = mesh.positions[tri.z];
    if (mesh.moving()) {
        p0 = lerpPoint(p0, mesh.positionsClose[tri.x], time);
        p1 = lerpPoint(p1, mesh.positionsClose[tri.y], time);
        p2 = lerpPoint(p2, mesh.positionsClose[tri.z], time);
    }
    glm::vec3 e1 = p1 - p0, e2 = p2 - p0;
    glm::vec3 p = p0 + e1 * u + e2 * v;
    glm::vec3 ng = glm::cross(e1, e2);
    float ngLen = glm::length(ng);
    ng = ngLen > 0.0f ? ng / ngLen : -dir;
    glm::vec3 ns = ng;
    if (!mesh.normals.empty()) {
        const auto& nA = mesh.normals;
        glm::vec3 n = nA[tri.x] * (1.0f - u - v) + nA[tri.y] * u + nA[tri.z] * v;
        if (!mesh.normalsClose.empty() && time > 0.0f) {
            const auto& nB = mesh.normalsClose;
            n = lerpPoint(n, nB[tri.x] * (1.0f - u - v) + nB[tri.y] * u + nB[tri.z] * v, time);
        }
        float len = glm::length(n);
        if (len > 0.0f && std::isfinite(len)) ns = n / len;
        if (glm::dot(ns, ng) < 0.0f) ng = -ng; // geometric normal on the side the shading normals face
    }
    const Material& mat = scene.materials[mesh.material];
    bool front = glm::dot(dir, ng) < 0.0f;
    glm::vec3 nf = front ? ns : -ns;  // shading normal facing the incoming ray
    glm::vec3 ngf = front ? ng : -ng; // geometric normal facing the incoming ray
    if (glm::dot(nf, ngf) <= 0.0f) nf = ngf;
    const ShadingSettings& rs = ctx.settings;

    if (front && maxComponent(mat.emission) > 0.0f) out.radiance += st.weight * mat.emission;

    if (mat.dielectric) {
        glm::vec3 weight = st.weight;
        // Beer's law over the distance travelled inside (the ray is leaving through a back face).
        if (!front) {
            weight *= glm::exp(-mat.absorption * t);
        }
        float eta = front ? 1.0f / mat.ior : mat.ior;
        float cosI = std::clamp(-glm::dot(dir, nf), 0.0f, 1.0f);
        glm::vec3 refr;
        bool canRefract = refractDirection(dir, nf, eta, refr);
        float r0 = fresnelR0(1.0f, mat.ior);
        // Schlick with the angle on the optically thinner side.
        float R = canRefract ? schlick(front ? cosI : std::clamp(-glm::dot(refr, nf), 0.0f, 1.0f), r0) : 1.0f;
        bool reflectRay;
        if (!canRefract) {
            reflectRay = true; // total internal reflection: reflect with probability 1
        } else {
            float P = rs.reflectProbability;
            float xi = smp.split;
            reflectRay = xi < P;
            weight *= reflectRay ? R / P : (1.0f - R) / (1.0f - P);
        }
        glm::vec3 newDir = reflectRay ? reflectDirection(dir, nf) : refr;
        if (maxComponent(weight) < kMinWeight) return;
        int refractions = st.refractions + (reflectRay ? 0 : 1);
        if (st.depth + 1 > rs.maxDepth || refractions > rs.maxRefractionDepth) {
            out.radiance += weight * environmentRadiance(scene.environment, newDir);
            return;
        }
        out.child = true;
        out.childType = reflectRay ? RayType::Reflection : RayType::Refraction;
        out.childOrg = offsetRayOrigin(p, reflectRay ? ngf : -ngf);
        out.childDir = newDir;
        out.childState = st;
        out.childState.weight = weight;
        out.childState.depth = uint8_t(st.depth + 1);
        out.childState.refractions = uint8_t(refractions);
        out.childState.key.bounce = st.depth + 1u;
        return;
    }

    // Direct lighting: one sample on one light, a shadow ray from it toward the hit (paper 3.2).
    bool lit = maxComponent(mat.diffuse) > 0.0f || maxComponent(mat.specular) > 0.0f;
    if (lit && !scene.lights.empty()) {
        // One light, chosen by power from its own sample dimension.
        uint32_t li = ctx.lightSelection.pick(smp.lightChoice);
        float lightPdf = ctx.lightSelection.pdf[li];
        const RectLight& light = scene.lights[li];
        glm::vec2 s = sampleCenteredSquare(smp.light);
        const glm::vec3* edges = &ctx.lightEdges[2 * li];
        glm::vec3 y = light.center + edges[0] * s.x + edges[1] * s.y;
        glm::vec3 toLight = y - p;
        float dist2 = glm::dot(toLight, toLight);
        if (dist2 > 0.0f) {
            glm::vec3 wi = toLight / std::sqrt(dist2);
            float cosX = glm::dot(nf, wi), cosL = -glm::dot(light.normal, wi);
            if (cosX > 0.0f && cosL > 0.0f && glm::dot(ngf, wi) > 0.0f) {
                // Phong BRDF: kd / pi + ks (n + 2) / (2 pi) cos^n(alpha), alpha between the mirrored
                // light direction and the view direction.
                glm::vec3 f = mat.diffuse * kInvPi;
                if (maxComponent(mat.specular) > 0.0f) {
                    float ca = std::max(0.0f, glm::dot(reflectDirection(-wi, nf), -dir));
                    f += mat.specular * ((mat.phongExponent + 2.0f) * 0.5f * kInvPi * std::pow(ca, mat.phongExponent));
                }
                // Estimate of L = f Le cosX cosL / r^2 * area / pdf-of-light-choice, with Le * area = intensity.
                glm::vec3 c = st.weight * f * light.intensity * (cosX * cosL / (dist2 * lightPdf));
                if (maxComponent(c) > 0.0f) {
                    out.shadow = true;
                    out.shadowLight = uint8_t(li);
                    out.shadowOrg = offsetRayOrigin(y, light.normal);
                    out.shadowDir = offsetRayOrigin(p, ngf) - out.shadowOrg;
                    out.shadowContribution = c;
                }
            }
        }
    }

    // Glossy reflection: the mirror direction perturbed by a Phong lobe (paper 3.3), weighted by Schlick.
    if (mat.reflects()) {
        glm::vec3 r = reflectDirection(dir, nf);
        if (mat.glossExponent > 0.0f) {
            Frame frame = Frame::aroundDirection(glm::normalize(r));
            r = frame.toWorld(samplePhongLobe(smp.gloss, mat.glossExponent));
        }
        if (glm::dot(r, ngf) <= 0.0f) return; // perturbed below the surface: no reflection
        glm::vec3 weight = st.weight * schlick3(std::clamp(-glm::dot(dir, nf), 0.0f, 1.0f), mat.reflect);
        if (maxComponent(weight) < kMinWeight) return;
        if (st.depth + 1 > rs.maxDepth) {
            out.radiance += weight * environmentRadiance(scene.environment, r);
            return;
        }
        out.child = true;
        out.childType = RayType::Reflection;
        out.childOrg = offsetRayOrigin(p, ngf);
        out.childDir = r;
        out.childState = st;
        out.childState.weight = weight;
        out.childState.depth = uint8_t(st.depth + 1);
        out.childState.key.bounce = st.depth + 1u;
    }
}

} // namespace drt
