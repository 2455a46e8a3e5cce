#include "renderer/kernels/material.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "renderer/kernels/bsdf.h"

namespace drt {

std::vector<ShadeMaterial> shadeMaterials(const std::vector<Material>& materials) {
    std::vector<ShadeMaterial> out;
    for (const Material& m : materials) {
        ShadeMaterial r{};
        r.phongN = 1.0f;
        r.special = m.textured() || maxComponent(m.emission) > 0.0f || m.dielectric || m.metallicRoughness;
        r.surface = m.dielectric ? 2 : (m.metallicRoughness ? 3 : 1);
        if (r.surface == 1) {
            for (int c = 0; c < 3; ++c)
                r.kd[c] = m.diffuse[c], r.ks[c] = m.specular[c], r.rf[c] = m.reflect[c];
            r.phongN = m.phongExponent;
            r.glossN = m.glossExponent;
            r.lit = lightSampled(m);
            r.reflects = m.reflects();
            r.glossy = m.reflects() && m.glossExponent > 0.0f;
        }
        out.push_back(r);
    }
    ShadeMaterial miss{};
    miss.phongN = 1.0f;
    out.push_back(miss);
    return out;
}

ShadeMaterialLanes::ShadeMaterialLanes(const std::vector<ShadeMaterial>& records) {
    count = int(records.size());
    stride = std::max<size_t>(kPermuted, (records.size() + 15) / 16 * 16);
    words = layOutAsColumns<uint32_t>(records, stride);
}

glm::vec3 materialAlbedo(const Material& m, float cosO, int n) {
    // The view ray arrives at angle acos(cosO) off the normal +z; incident directions stratified on
    // the hemisphere (uniform in cos theta and phi: pdf 1 / (2 pi)).
    float sinO = std::sqrt(std::max(0.0f, 1.0f - cosO * cosO));
    glm::vec3 d(sinO, 0.0f, -cosO);
    double sum[3] = {0, 0, 0};
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            float c = (float(a) + 0.5f) / float(n), phi = 2.0f * kPi * (float(b) + 0.5f) / float(n);
            float s = std::sqrt(1.0f - c * c);
            glm::vec3 wi(s * std::cos(phi), s * std::sin(phi), c);
            Rgb f = surfaceBrdf(c, d.z, glm::dot(wi, d), m.diffuse.x, m.diffuse.y, m.diffuse.z, m.specular.x,
                                m.specular.y, m.specular.z, m.phongExponent, m.reflect.x, m.reflect.y,
                                m.reflect.z);
            double w = double(c) * 2.0 * double(kPi) / double(n * n);
            sum[0] += f.r * w;
            sum[1] += f.g * w;
            sum[2] += f.b * w;
        }
    // The reflection ray carries F, the whole lobe (samples below the surface are folded back).
    glm::vec3 refl(0.0f);
    if (m.reflects())
        refl = {schlick(cosO, m.reflect.x), schlick(cosO, m.reflect.y), schlick(cosO, m.reflect.z)};
    return glm::vec3(float(sum[0]), float(sum[1]), float(sum[2])) + refl;
}

} // namespace drt
