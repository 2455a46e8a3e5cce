#pragma once
#include <string>

#include "apps/view/render_loop.h"
#include "apps/view/window.h"

namespace drt::view {

/// A scripted event on the view; true when it changed the controls (a new render). `script`: the
/// file it came from (its errors name it).
bool applyEvent(const Event& e, const std::string& script, ViewState& v, Controls& c, RenderLoop& loop,
                Window& window, const Published& shown);

/// The mouse this frame (unless the panel has it): left drag orbits, a left click focuses on the
/// surface under the cursor, right drag flies; true when the camera moved.
bool handleMouse(GLFWwindow* window, int ww, int wh, int width, int height, ViewState& v, Controls& c,
                 RenderLoop& loop);

/// The keys this frame (unless the panel has them): WASD/QE fly, space plays, P saves a screenshot,
/// Tab toggles the panel, Escape closes; true when the camera moved.
bool handleKeys(GLFWwindow* window, ViewState& v, Controls& c, RenderLoop& loop, const Published& shown);

/// The panel (Tab hides it): statistics, then the controls under their header; true when a control
/// changed the render.
bool drawPanel(ViewState& v, Controls& c, RenderLoop& loop, const Published& shown);

} // namespace drt::view
