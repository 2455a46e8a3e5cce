#pragma once
#include <string>
#include <vector>

#define GL_SILENCE_DEPRECATION
#define GL_GLEXT_PROTOTYPES // glBlitFramebuffer and the framebuffer calls (OpenGL 3.0 core)
#include <GLFW/glfw3.h>

#include "apps/view/view.h"

namespace drt::view {

/// The window: GLFW with an OpenGL 3.3 core context and Dear ImGui, the shown pass as a texture
/// blitted to fill it, and the whole window read back for --capture-window.
class Window {
  public:
    /// Opens a width x height window titled for `scene` (vsync unless `unthrottled`).
    Window(int width, int height, const std::string& scene, bool unthrottled);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;
    GLFWwindow* glfw() const { return window_; }
    bool shouldClose() const { return glfwWindowShouldClose(window_); }
    void close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
    /// The pass's image through the display transform at `exposure` into the texture (the render
    /// threads' display bytes when they were made at that exposure).
    void upload(const Published& shown, float exposure);
    /// Starts an ImGui frame; returns the framebuffer's and the window's size.
    void beginFrame(int& fbw, int& fbh, int& ww, int& wh);
    /// Draws the image and the panel over it; with `capture`, saves the whole window there first
    /// (when the window is closing); then swaps.
    void endFrame(int fbw, int fbh, const std::string& capture);

  private:
    GLFWwindow* window_ = nullptr;
    GLuint texture_ = 0, imageFramebuffer_ = 0; // the shown pass, and a framebuffer to blit it from
    int textureWidth_ = 0, textureHeight_ = 0;
    std::vector<unsigned char> rgba_;
};

} // namespace drt::view
