#include "apps/view/window.h"

#include <cmath>
#include <cstdio>

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "common/error.h"

namespace drt::view {

Window::Window(int width, int height, const std::string& scene, bool unthrottled) {
    glfwSetErrorCallback(
        [](int code, const char* msg) { std::fprintf(stderr, "drt-view: GLFW error %d: %s\n", code, msg); });
    if (!glfwInit()) throw Error("drt-view", "cannot initialise GLFW (is there a display? try xvfb-run)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, ("drt-view: " + scene).c_str(), nullptr, nullptr);
    if (!window_) {
        glfwTerminate();
        throw Error("drt-view", "cannot open a window with OpenGL 3.3 core");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(unthrottled ? 0 : 1);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    glGenTextures(1, &texture_);
    glGenFramebuffers(1, &imageFramebuffer_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

Window::~Window() {
    glDeleteFramebuffers(1, &imageFramebuffer_);
    glDeleteTextures(1, &texture_);
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window_);
    glfwTerminate();
}

void Window::upload(const Published& shown, float exposure) {
    const Image& img = shown.image;
    // The render threads' display image, unless the exposure moved since the pass began.
    const std::vector<unsigned char>* shownRgba = &shown.rgba;
    if (shown.exposure != exposure || shown.rgba.size() != img.pixels.size() * 4) {
        toRgba8(img, windowDisplay(exposure), rgba_);
        shownRgba = &rgba_;
    }
    glBindTexture(GL_TEXTURE_2D, texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (img.width != textureWidth_ || img.height != textureHeight_) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, img.width, img.height, 0, GL_BGRA, GL_UNSIGNED_BYTE,
                     shownRgba->data());
        textureWidth_ = img.width, textureHeight_ = img.height;
        glBindFramebuffer(GL_READ_FRAMEBUFFER, imageFramebuffer_);
        glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture_, 0);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    } else {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, img.width, img.height, GL_BGRA, GL_UNSIGNED_BYTE,
                        shownRgba->data());
    }
}

void Window::beginFrame(int& fbw, int& fbh, int& ww, int& wh) {
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    glfwGetFramebufferSize(window_, &fbw, &fbh);
    glfwGetWindowSize(window_, &ww, &wh);
}

namespace {

/// The whole window as drawn (panel included), rows flipped to top-down, as a linear image.
void saveWindow(int fbw, int fbh, const std::string& path) {
    std::vector<unsigned char> px(size_t(fbw) * size_t(fbh) * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, fbw, fbh, GL_RGB, GL_UNSIGNED_BYTE, px.data());
    Image win(fbw, fbh);
    for (int y = 0; y < fbh; ++y)
        for (int x = 0; x < fbw; ++x)
            for (int k = 0; k < 3; ++k) {
                float v = float(px[(size_t(fbh - 1 - y) * size_t(fbw) + size_t(x)) * 3 + size_t(k)]) / 255.0f;
                win.at(x, y)[k] = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
            }
    writeImage(win, path, Display{0.0f, ToneMap::Clamp});
}

} // namespace

void Window::endFrame(int fbw, int fbh, const std::string& capture) {
    ImGui::Render();
    glViewport(0, 0, fbw, fbh);
    // The image fills the window, copied by a blit (no shading or blending: with software GL a
    // textured full-window quad was most of the window's cost), its first row at the top (the
    // window's own row order: with the texture's format, Mesa's blit is a copy); the panel is drawn
    // over it. A minimised window has no size: nothing to draw.
    if (fbw > 0 && fbh > 0 && textureWidth_ > 0) {
        glBindFramebuffer(GL_READ_FRAMEBUFFER, imageFramebuffer_);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
        glBlitFramebuffer(0, 0, textureWidth_, textureHeight_, 0, fbh, fbw, 0, GL_COLOR_BUFFER_BIT,
                          GL_NEAREST);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    } else {
        glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT);
    }
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!capture.empty() && shouldClose() && fbw > 0 && fbh > 0) saveWindow(fbw, fbh, capture);
    glfwSwapBuffers(window_);
}

} // namespace drt::view
