#pragma once
// The JSON scene reader's shared pieces (scene_json.cpp reads the file, json_objects.cpp its objects).
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "renderer/scene/scene.h"

namespace drt::jsonscene {

using nlohmann::json;

/// A JSON object being read: remembers its place in the file and which keys were used, so an
/// unknown key or a wrong type is reported with its full path.
class Node {
  public:
    Node(const std::string& file, const json& j, std::string path)
        : file_(file), j_(j), path_(std::move(path)) {
        if (!j_.is_object()) fail("expected an object");
    }
    [[noreturn]] void fail(const std::string& msg) const { throw Error(file_, path_ + ": " + msg); }
    [[noreturn]] void failKey(const std::string& key, const std::string& msg) const {
        throw Error(file_, sub(key) + ": " + msg);
    }
    std::string sub(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    bool has(const std::string& key) const { return j_.contains(key); }
    const json& raw(const std::string& key) {
        used_.insert(key);
        return j_.at(key);
    }
    /// A number in [lo, hi], compared as the float it is stored in (so that a bound is its own
    /// value's minimum), finite as a float (1e39 is not).
    float number(const std::string& key, float def, float lo = -INFINITY, float hi = INFINITY) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_number()) failKey(key, "expected a number");
        double d = v.get<double>();
        float f = float(d);
        if (!std::isfinite(d) || !std::isfinite(f) || f < lo || f > hi) failKey(key, outOfRange(d, lo, hi));
        return f;
    }
    int integer(const std::string& key, int def, int lo, int hi) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_number_integer()) failKey(key, "expected an integer");
        long long d = v.get<long long>();
        if (d < lo || d > hi)
            failKey(key, "value out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return int(d);
    }
    bool boolean(const std::string& key, bool def) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_boolean()) failKey(key, "expected true or false");
        return v.get<bool>();
    }
    std::string string(const std::string& key, const std::string& def) {
        if (!has(key)) return def;
        const json& v = raw(key);
        if (!v.is_string()) failKey(key, "expected a string");
        return v.get<std::string>();
    }
    /// Three numbers (or one, for a grey triple), each in [lo, hi] (positions and directions: at most
    /// 1e30 in size; colours and coefficients give their physical range).
    glm::vec3 vec3(const std::string& key, glm::vec3 def, float lo = -1e30f, float hi = 1e30f) {
        if (!has(key)) return def;
        return toVec3(raw(key), sub(key), lo, hi);
    }
    glm::vec3 toVec3(const json& v, const std::string& where, float lo = -1e30f, float hi = 1e30f) const {
        auto component = [&](const json& c) {
            double d = c.get<double>();
            float f = float(d);
            if (!std::isfinite(d) || !std::isfinite(f) || f < lo || f > hi)
                throw Error(file_, where + ": " + outOfRange(d, lo, hi));
            return f;
        };
        if (v.is_number()) return glm::vec3(component(v)); // a single number means a grey triple
        if (!v.is_array() || v.size() != 3) throw Error(file_, where + ": expected an array of 3 numbers");
        glm::vec3 r;
        for (int i = 0; i < 3; ++i) {
            if (!v[size_t(i)].is_number()) throw Error(file_, where + ": expected an array of 3 numbers");
            r[i] = component(v[size_t(i)]);
        }
        return r;
    }
    /// "value out of range: V, allowed [lo, hi]" (the bounds below 1e30 in size: beyond are none).
    static std::string outOfRange(double d, float lo, float hi) {
        auto num = [](double x) {
            char b[32];
            std::snprintf(b, sizeof b, "%g", x);
            return std::string(b);
        };
        bool hasLo = std::abs(lo) < 1e30f, hasHi = std::abs(hi) < 1e30f;
        std::string range = hasLo && hasHi ? ", allowed [" + num(lo) + ", " + num(hi) + "]"
                            : hasLo        ? ", allowed at least " + num(lo)
                            : hasHi        ? ", allowed at most " + num(hi)
                                           : "";
        return "value out of range: " + num(d) + range;
    }
    Node object(const std::string& key) { return Node(file_, raw(key), sub(key)); }
    /// Call after reading: any key not read is unknown.
    void done() const {
        for (auto it = j_.begin(); it != j_.end(); ++it)
            if (!used_.count(it.key())) failKey(it.key(), "unknown key");
    }
    const std::string& file() const { return file_; }
    const std::string& path() const { return path_; }

  private:
    const std::string& file_;
    const json& j_;
    std::string path_;
    std::set<std::string> used_;
};

/// Material names to their index in the scene.
using MaterialIndex = std::map<std::string, uint32_t>;

/// The scene file's "objects": meshes of shapes, checkerboards and merged glTF files, each with its
/// transform, keyframes or motion, into `scene`.
void readObjects(Node& root, const std::string& path, Scene& scene, MaterialIndex& materialIndex);

} // namespace drt::jsonscene
