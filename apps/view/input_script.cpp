#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "apps/view/input.h"
#include "apps/view/view.h"
#include "common/error.h"

namespace drt::view {

std::vector<Event> readEvents(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error(path, "cannot open the input script");
    std::vector<Event> events;
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        Event e;
        long long frame;
        if (!(ls >> frame >> e.action) || frame < 0)
            throw Error(path, "line " + std::to_string(lineNo) + ": expected \"FRAME ACTION [ARGS]\"");
        e.frame = uint64_t(frame);
        for (std::string a; ls >> a;)
            e.args.push_back(a);
        static const std::map<std::string, size_t> arity = {{"click", 2}, {"drag", 2},       {"key", 1},
                                                            {"set", 2},   {"screenshot", 1}, {"close", 0}};
        auto it = arity.find(e.action);
        if (it == arity.end())
            throw Error(path, "line " + std::to_string(lineNo) + ": unknown action \"" + e.action + "\"");
        if (e.args.size() != it->second)
            throw Error(path, "line " + std::to_string(lineNo) + ": " + e.action + " takes " +
                                  std::to_string(it->second) + " arguments");
        events.push_back(e);
    }
    return events;
}

namespace {

/// A scripted "set NAME VALUE": the window's own state (panel, controls' header, exposure) or a
/// control of the render (then true).
bool applySet(const std::string& what, float value, const std::string& script, ViewState& v, Controls& c,
              RenderLoop& loop) {
    if (what == "panel")
        v.showPanel = value != 0.0f;
    else if (what == "controls")
        v.openControls = value != 0.0f;
    else if (what == "exposure")
        v.exposure = value, loop.setExposure(value);
    else if (what == "aperture")
        c.camera.aperture = value;
    else if (what == "focus")
        c.camera.focusDistance = value;
    else if (what == "light_size")
        c.lightSize = value;
    else if (what == "phong_exp")
        c.phongExp = value;
    else if (what == "shutter")
        c.camera.shutterClose = std::min(1.0f, c.camera.shutterOpen + value);
    else if (what == "spp")
        c.perFrame = int(value);
    else if (what == "frame")
        c.frame = value;
    else if (what == "follow")
        v.followPath = v.hasPath && value != 0.0f;
    else if (what == "naive")
        c.naive = value != 0.0f;
    else if (what == "volumes")
        c.volumes = value != 0.0f;
    else
        throw Error(script, "set: unknown control \"" + what + "\"");
    return what != "panel" && what != "controls" && what != "exposure";
}

} // namespace

bool applyEvent(const Event& e, const std::string& script, ViewState& v, Controls& c, RenderLoop& loop,
                Window& window, const Published& shown) {
    if (e.action == "close") {
        window.close();
    } else if (e.action == "screenshot" && shown.image.width > 0) {
        saveScreenshot(shown.image, e.args[0], v.exposure);
    } else if (e.action == "click") {
        loop.requestFocus({std::stof(e.args[0]) + 0.5f, std::stof(e.args[1]) + 0.5f});
    } else if (e.action == "drag") {
        orbit(c.camera, std::stof(e.args[0]), std::stof(e.args[1]));
        v.followPath = false;
        return true;
    } else if (e.action == "key") {
        char k = e.args[0][0];
        glm::vec3 mv(k == 'd' ? 1.0f : (k == 'a' ? -1.0f : 0.0f), k == 'e' ? 1.0f : (k == 'q' ? -1.0f : 0.0f),
                     k == 'w' ? 1.0f : (k == 's' ? -1.0f : 0.0f));
        fly(c.camera, mv, 0.0f, 0.0f);
        v.followPath = false;
        return true;
    } else if (e.action == "set") {
        return applySet(e.args[0], std::stof(e.args[1]), script, v, c, loop);
    }
    return false;
}

} // namespace drt::view
