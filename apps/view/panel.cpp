#include <algorithm>
#include <cmath>

#include <imgui.h>

#include "apps/view/input.h"
#include "sampling/registry.h"

namespace drt::view {

bool handleMouse(GLFWwindow* window, int ww, int wh, int width, int height, ViewState& v, Controls& c,
                 RenderLoop& loop) {
    bool changed = false;
    ImGuiIO& io = ImGui::GetIO();
    if (!io.WantCaptureMouse && ww > 0 && wh > 0) {
        double x, y;
        glfwGetCursorPos(window, &x, &y);
        bool left = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
        bool right = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
        if ((left || right) && !v.dragging) v.dragging = true, v.dragged = false, v.lastX = x, v.lastY = y;
        if (v.dragging && (left || right) && (x != v.lastX || y != v.lastY)) {
            if (left)
                orbit(c.camera, float(x - v.lastX), float(y - v.lastY));
            else
                fly(c.camera, glm::vec3(0.0f), float(x - v.lastX), float(y - v.lastY));
            v.dragged = true;
            changed = true;
            v.followPath = false;
            v.lastX = x, v.lastY = y;
        }
        if (v.dragging && !left && !right) {
            if (!v.dragged)
                loop.requestFocus(
                    {float(x) * float(width) / float(ww), float(y) * float(height) / float(wh)});
            v.dragging = false;
        }
    }
    return changed;
}

bool handleKeys(GLFWwindow* window, ViewState& v, Controls& c, RenderLoop& loop, const Published& shown) {
    bool changed = false;
    ImGuiIO& io = ImGui::GetIO();
    if (!io.WantCaptureKeyboard) {
        glm::vec3 mv(0.0f);
        if (glfwGetKey(window, GLFW_KEY_W) == GLFW_PRESS) mv.z += 1.0f;
        if (glfwGetKey(window, GLFW_KEY_S) == GLFW_PRESS) mv.z -= 1.0f;
        if (glfwGetKey(window, GLFW_KEY_D) == GLFW_PRESS) mv.x += 1.0f;
        if (glfwGetKey(window, GLFW_KEY_A) == GLFW_PRESS) mv.x -= 1.0f;
        if (glfwGetKey(window, GLFW_KEY_E) == GLFW_PRESS) mv.y += 1.0f;
        if (glfwGetKey(window, GLFW_KEY_Q) == GLFW_PRESS) mv.y -= 1.0f;
        if (mv != glm::vec3(0.0f)) fly(c.camera, mv, 0.0f, 0.0f), changed = true, v.followPath = false;
        // Edges of the space, P and Escape keys.
        bool space = glfwGetKey(window, GLFW_KEY_SPACE) == GLFW_PRESS,
             p = glfwGetKey(window, GLFW_KEY_P) == GLFW_PRESS;
        if (space && !v.spaceWasDown && loop.scene().animation.frames > 0) v.playing = !v.playing;
        if (p && !v.pWasDown) saveScreenshot(shown.image, "drt-view.png", v.exposure);
        v.spaceWasDown = space;
        v.pWasDown = p;
        bool tab = glfwGetKey(window, GLFW_KEY_TAB) == GLFW_PRESS;
        if (tab && !v.tabWasDown) v.showPanel = !v.showPanel;
        v.tabWasDown = tab;
        if (glfwGetKey(window, GLFW_KEY_ESCAPE) == GLFW_PRESS) glfwSetWindowShouldClose(window, GLFW_TRUE);
    }
    return changed;
}

bool drawPanel(ViewState& v, Controls& c, RenderLoop& loop, const Published& shown) {
    bool changed = false;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin("drt", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    const RenderStats& st = shown.stats;
    double rays = double(st.totalRays());
    ImGui::Text("%.1f fps, %.1f Mrays/s, %d / %d spp", v.fps,
                shown.passSeconds > 0 ? rays / shown.passSeconds * 1e-6 : 0.0, shown.samples, shown.target);
    for (int t = 0; t < kRayTypeCount; ++t)
        ImGui::Text(
            "%-10s %9llu rays %5.2f lanes", rayTypeName(RayType(t)), (unsigned long long)st.rays[size_t(t)],
            st.packets[size_t(t)] ? double(st.activeLanes[size_t(t)]) / double(st.packets[size_t(t)]) : 0.0);
    if (v.openControls >= 0) ImGui::SetNextItemOpen(v.openControls == 1), v.openControls = -1;
    if (ImGui::CollapsingHeader("controls")) {
        ImGui::PushItemWidth(160.0f);
        float sceneSize = std::max(1e-3f, glm::length(c.camera.target - c.camera.position));
        changed |= ImGui::SliderFloat("aperture", &c.camera.aperture, 0.0f, 0.2f * sceneSize, "%.4f");
        changed |=
            ImGui::SliderFloat("focus", &c.camera.focusDistance, 1e-3f * sceneSize, 4.0f * sceneSize, "%.3f");
        float size = c.lightSize >= 0.0f
                         ? c.lightSize
                         : (loop.scene().lights.empty() ? 0.0f : loop.scene().lights[0].size.x);
        if (ImGui::SliderFloat("light size", &size, 0.0f, sceneSize, "%.3f"))
            c.lightSize = size, changed = true;
        float pe = c.phongExp > 0.0f ? c.phongExp : 256.0f;
        if (ImGui::SliderFloat("phong exponent", &pe, 1.0f, 8192.0f, "%.0f", ImGuiSliderFlags_Logarithmic))
            c.phongExp = pe, changed = true;
        float shutter = c.camera.shutterClose - c.camera.shutterOpen;
        if (ImGui::SliderFloat("shutter", &shutter, 0.0f, 1.0f))
            c.camera.shutterClose = std::min(1.0f, c.camera.shutterOpen + shutter), changed = true;
        int sppIndex = c.perFrame >= 16 ? 2 : (c.perFrame >= 4 ? 1 : 0);
        if (ImGui::Combo("spp per frame", &sppIndex,
                         "1\0"
                         "4\0"
                         "16\0"))
            c.perFrame = sppIndex == 0 ? 1 : (sppIndex == 1 ? 4 : 16), changed = true;
        if (ImGui::BeginCombo("sampler", c.sampler.c_str())) {
            for (const SamplerInfo& s : samplerRegistry())
                if (ImGui::Selectable(s.name.c_str(), s.name == c.sampler))
                    c.sampler = s.name, changed = true;
            ImGui::EndCombo();
        }
        bool sudoku = c.tiling == "sudoku16";
        if (ImGui::Checkbox("sudoku16 tiling", &sudoku))
            c.tiling = sudoku ? "sudoku16" : "regular4", changed = true;
        changed |= ImGui::Checkbox("naive (one ray at a time)", &c.naive);
        if (!loop.scene().volumes.empty()) changed |= ImGui::Checkbox("volumes", &c.volumes);
        if (loop.scene().hasSky) {
            // The sun by elevation and azimuth (degrees), turbidity and pollution.
            glm::vec3 d = glm::normalize(c.sky.sunDirection);
            float elevation = glm::degrees(std::asin(std::clamp(d.y, -1.0f, 1.0f)));
            float azimuth = glm::degrees(std::atan2(d.z, d.x));
            bool sun = ImGui::SliderFloat("sun elevation", &elevation, -10.0f, 90.0f);
            sun |= ImGui::SliderFloat("sun azimuth", &azimuth, -180.0f, 180.0f);
            if (sun) {
                float e = glm::radians(elevation), a = glm::radians(azimuth);
                c.sky.sunDirection = {std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a)};
                changed = true;
            }
            changed |= ImGui::SliderFloat("turbidity", &c.sky.turbidity, 1.7f, 10.0f);
            changed |= ImGui::SliderFloat("pollution", &c.sky.pollution, 0.0f, 1.0f);
        }
        if (ImGui::SliderFloat("exposure (EV)", &v.exposure, -10.0f, 10.0f)) loop.setExposure(v.exposure);
        if (loop.scene().animation.frames > 0) {
            if (ImGui::Button(v.playing ? "pause" : "play")) v.playing = !v.playing;
            ImGui::SameLine();
            int f = int(c.frame);
            if (ImGui::SliderInt("frame", &f, 0, loop.scene().animation.frames - 1))
                c.frame = float(f), changed = true;
            if (v.hasPath) changed |= ImGui::Checkbox("follow camera path", &v.followPath);
        }
        if (ImGui::Button("screenshot")) {
            saveScreenshot(shown.image, "drt-view.png", v.exposure);
            writeImage(shown.image, "drt-view.exr");
        }
        ImGui::PopItemWidth();
        ImGui::TextUnformatted("drag: orbit, right drag: look, WASD/QE: fly");
        ImGui::TextUnformatted("click: focus, space: play, P: screenshot");
        ImGui::TextUnformatted("Tab: hide or show this panel");
    }
    ImGui::End();
    return changed;
}

} // namespace drt::view
