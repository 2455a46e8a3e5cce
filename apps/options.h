#pragma once
// Command-line pieces shared by the apps: render options, scene overrides and the JSON report.
#include <cmath>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "renderer/renderer.h"

namespace drt {

/// Values given on the command line that replace the scene file's.
struct SceneOverrides {
    float aperture = -1.0f, focus = -1.0f, lightSize = -1.0f, phongExp = -1.0f;
    float time = -1.0f, shutter = -1.0f;
    float exposure = NAN; // EV of 8-bit outputs (NaN: the scene's camera.exposure)
    bool noSky = false;   // the sky's mean colour instead of the sky
};

/// Stops OpenBLAS's thread pool, which OpenImageIO's dependencies (OpenCV, LAPACK) load into every
/// drt process: its threads busy-wait for about 0.1 s after start-up (2^28 cycles) before they
/// sleep, which on two cores took half the machine from a first frame (cornell at 1 spp: 0.063 ->
/// 0.032 s). drt makes no BLAS calls; OpenBLAS restarts the pool if anything ever does. A no-op
/// where OpenBLAS is not loaded. The apps call it first thing.
void stopIdleBlasThreads();

/// The middle value of v (the upper of the two middle ones for an even count); v must not be empty.
double median(std::vector<double> v);

/// --res WxH into rs.width and rs.height.
void addResolutionOption(CLI::App& app, RenderSettings& rs, const std::string& help);
/// The check of a float option: a finite number in [lo, hi], compared as the float it is stored in
/// (CLI::Range lets NaN through, its comparisons being false, and compares the text's double with
/// the bounds, so that a bound given as a float literal refuses its own value).
CLI::Validator floatRange(float lo, float hi);
void addRenderOptions(CLI::App& app, RenderSettings& rs, SceneOverrides& ov, std::string& mode,
                      std::string& width);
/// Turns the parsed strings into settings; throws drt::Error for bad values.
void finishRenderOptions(RenderSettings& rs, const std::string& mode);
void applyOverrides(Scene& scene, const SceneOverrides& ov);
void applyCameraOverrides(CameraDesc& camera, const SceneOverrides& ov);
/// The distribution effects isolateFeature keeps alone: dof, soft-shadows, gloss, motion-blur.
const std::vector<std::string>& featureNames();
/// Poses `frame` (when >= 0) and turns every distribution effect but `feature` off: a pinhole
/// camera, point lights, mirrors for glossy reflection, a closed shutter. Throws drt::Error naming
/// --feature for an unknown one.
void isolateFeature(Scene& s, const std::string& feature, int frame);
TraceWidth parseTraceWidth(const std::string& s);
nlohmann::json makeReport(const Renderer& r, const RenderSettings& rs, const RenderStats& stats);
/// Handles a CLI11 parse outcome: help goes to stdout (exit 0), an error is one line on stderr (exit 2).
int reportParseError(const CLI::App& app, const CLI::ParseError& e, const std::string& program);
/// Runs a matplotlib script (Debian's python3) as `python3 script CSV PNG TITLE`, writing the PNG
/// whole or not at all; throws drt::Error naming the PNG when plotting fails.
void runPlotScript(const std::string& script, const std::string& csv, const std::string& png,
                   const std::string& title);
/// Writes text under a temporary name and renames it into place.
void writeTextAtomically(const std::string& path, const std::string& text);

} // namespace drt
