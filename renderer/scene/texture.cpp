#include "renderer/scene/texture.h"

#include <algorithm>
#include <atomic>
#include <deque>
#include <initializer_list>
#include <memory>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include "common/error.h"

namespace drt {

namespace {

OIIO::TextureOpt::Wrap oiioWrap(TextureWrap w) {
    switch (w) {
    case TextureWrap::Clamp:
        return OIIO::TextureOpt::WrapClamp;
    case TextureWrap::Mirror:
        return OIIO::TextureOpt::WrapMirror;
    case TextureWrap::Repeat:
        break;
    }
    return OIIO::TextureOpt::WrapPeriodic;
}

/// A file name whose extension tells OpenImageIO the encoded bytes' format (read off their magic
/// numbers), for reading them from memory.
std::string nameForBytes(const std::vector<unsigned char>& b) {
    auto starts = [&](std::initializer_list<unsigned char> magic) {
        return b.size() >= magic.size() && std::equal(magic.begin(), magic.end(), b.begin());
    };
    if (starts({0x89, 'P', 'N', 'G'})) return "memory.png";
    if (starts({0xff, 0xd8, 0xff})) return "memory.jpg";
    if (starts({'v', '/', '1', 0x01})) return "memory.exr";
    if (starts({'#', '?'})) return "memory.hdr";
    if (starts({'I', 'I', '*', 0}) || starts({'M', 'M', 0, '*'})) return "memory.tif";
    if (starts({'R', 'I', 'F', 'F'})) return "memory.webp";
    if (starts({'B', 'M'})) return "memory.bmp";
    return "memory.png"; // the reader then says what is wrong
}

constexpr int64_t kMaxTexturePixels = int64_t(1) << 24; // 16 Mpixels (4096 x 4096)
constexpr int kTileSize = 64;                           // texels on a side of a cached tile

} // namespace

struct TextureSet::Impl {
    /// One image: its name in the TextureSystem, its linear half-float EXR bytes, tiled and
    /// MIP-mapped (which the TextureSystem reads through the proxy, so both live as long as the
    /// set), and its options.
    struct Entry {
        OIIO::ustring name;
        std::vector<unsigned char> exr;
        std::unique_ptr<OIIO::Filesystem::IOMemReader> reader;
        OIIO::TextureSystem::TextureHandle* handle = nullptr;
        OIIO::TextureOpt::Wrap wrapS, wrapT;
        int channels = 3;
        glm::ivec2 size{0};
    };
    OIIO::TextureSystem* ts = nullptr;
    std::deque<Entry> entries;
};

TextureSet::TextureSet() : impl_(std::make_unique<Impl>()) {
    // OpenImageIO's process-wide TextureSystem (a private one cannot be destroyed cleanly: 2.4's
    // TextureSystem::destroy deletes it through the wrong type, which AddressSanitizer reports).
    // The set's images come tiled and MIP-mapped (add); automip would make the levels of any other.
    impl_->ts = OIIO::TextureSystem::create(true);
    impl_->ts->attribute("automip", 1);
    impl_->ts->attribute("autotile", kTileSize);
}

TextureSet::~TextureSet() {
    // Close this set's images and drop their tiles: the proxies they read from go with the set.
    for (const Impl::Entry& e : impl_->entries)
        impl_->ts->invalidate(e.name, true);
}

int TextureSet::add(const std::string& source, const std::string& name,
                    const std::vector<unsigned char>& bytes, bool srgb, TextureWrap wrapS,
                    TextureWrap wrapT) {
    // Decode from memory to float.
    if (bytes.empty()) throw Error(source, "image " + name + " is empty");
    OIIO::Filesystem::IOMemReader mem(const_cast<unsigned char*>(bytes.data()), bytes.size());
    OIIO::ImageBuf src(nameForBytes(bytes), 0, 0, nullptr, nullptr, &mem);
    // The header first: refuse sizes no scene needs before allocating for them.
    const OIIO::ImageSpec& header = src.spec();
    if (!src.has_error() && (int64_t(header.width) * header.height > kMaxTexturePixels || header.depth > 1))
        throw Error(source, "image " + name + " is " + std::to_string(header.width) + "x" +
                                std::to_string(header.height) + ": more than " +
                                std::to_string(kMaxTexturePixels >> 20) + " Mpixels");
    if (src.has_error() || !src.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
        std::string msg = src.geterror();
        msg = msg.substr(0, msg.find('\n'));
        throw Error(source, "cannot decode image " + name + (msg.empty() ? "" : ": " + msg));
    }
    const OIIO::ImageSpec& spec = src.spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw Error(source, "image " + name + " has no pixels");
    // RGB(A) in linear values: grey becomes RGB, sRGB-encoded colour is decoded (alpha stays).
    int channels = spec.nchannels >= 4 ? 4 : 3;
    int map[4] = {0, spec.nchannels >= 3 ? 1 : 0, spec.nchannels >= 3 ? 2 : 0, spec.nchannels >= 4 ? 3 : -1};
    if (spec.nchannels == 2) map[3] = 1, channels = 4; // grey + alpha
    OIIO::ImageBuf rgb = OIIO::ImageBufAlgo::channels(src, channels, {map, channels});
    OIIO::ImageBuf lin = srgb ? OIIO::ImageBufAlgo::colorconvert(rgb, "sRGB", "linear") : rgb;
    if (lin.has_error()) throw Error(source, "cannot convert image " + name + ": " + lin.geterror());
    // NaN and Inf (float images) become black: no texel may carry them into a pixel.
    OIIO::ImageBufAlgo::fixNonFinite(lin, lin, OIIO::ImageBufAlgo::NONFINITE_BLACK);
    // Into memory as half-float EXR, which the TextureSystem then reads through a proxy.
    Impl::Entry& e = impl_->entries.emplace_back();
    // Names unique in the process (the TextureSystem is shared by every set).
    static std::atomic<uint64_t> serial{0};
    e.name = OIIO::ustring("drt-texture:" + std::to_string(serial.fetch_add(1)) + ".exr");
    {
        // Tiled, with its MIP levels made here (each the 2x2 box average of the one above, sizes
        // rounded down as OpenEXR does): the TextureSystem reads tiles as they are needed instead of
        // making each level from the full image on first use (most of a first frame's texture time).
        OIIO::Filesystem::IOVecOutput vec(e.exr);
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create("openexr");
        if (!out || !out->set_ioproxy(&vec))
            throw Error(source, "cannot prepare image " + name + ": no OpenEXR writer");
        OIIO::ImageSpec level = lin.spec();
        level.x = level.y = level.full_x = level.full_y = 0; // the data window is the texture
        level.full_width = level.width;
        level.full_height = level.height;
        level.set_format(OIIO::TypeDesc::HALF);
        level.tile_width = level.tile_height = kTileSize;
        level.tile_depth = 1;
        level.attribute("textureformat", "Plain Texture");
        level.attribute("openexr:roundingmode", 0); // ROUND_DOWN
        level.attribute("compression", "none");
        std::vector<float> pixels(size_t(level.width) * size_t(level.height) * size_t(channels));
        OIIO::ROI all = lin.roi();
        all.chbegin = 0, all.chend = channels;
        if (!lin.get_pixels(all, OIIO::TypeDesc::FLOAT, pixels.data()))
            throw Error(source, "cannot prepare image " + name + ": " + lin.geterror());
        for (bool first = true;; first = false) {
            if (!out->open(e.name.string(), level,
                           first ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendMIPLevel) ||
                !out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()))
                throw Error(source, "cannot prepare image " + name + ": " + out->geterror());
            if (level.width == 1 && level.height == 1) break;
            // The next level: each texel the mean of the (up to) 2x2 texels above it.
            int w = level.width, h = level.height, nw = std::max(1, w / 2), nh = std::max(1, h / 2);
            int sx = w > 1 ? 2 : 1, sy = h > 1 ? 2 : 1;
            std::vector<float> next(size_t(nw) * size_t(nh) * size_t(channels));
            for (int y = 0; y < nh; ++y)
                for (int x = 0; x < nw; ++x)
                    for (int c = 0; c < channels; ++c) {
                        float sum = 0.0f;
                        for (int j = 0; j < sy; ++j)
                            for (int i = 0; i < sx; ++i)
                                sum += pixels[(size_t(y * sy + j) * size_t(w) + size_t(x * sx + i)) *
                                                  size_t(channels) +
                                              size_t(c)];
                        next[(size_t(y) * size_t(nw) + size_t(x)) * size_t(channels) + size_t(c)] =
                            sum / float(sx * sy);
                    }
            pixels = std::move(next);
            level.width = level.full_width = nw;
            level.height = level.full_height = nh;
        }
        if (!out->close()) throw Error(source, "cannot prepare image " + name + ": " + out->geterror());
    }
    e.reader = std::make_unique<OIIO::Filesystem::IOMemReader>(e.exr.data(), e.exr.size());
    OIIO::ImageSpec config;
    void* proxy = e.reader.get();
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    if (!impl_->ts->imagecache()->add_file(e.name, nullptr, &config))
        throw Error(source, "cannot add image " + name + " to the texture cache: " + impl_->ts->geterror());
    e.handle = impl_->ts->get_texture_handle(e.name);
    // Every tile of every level into the cache now, while the scene loads: read on first use they
    // were ~5% of billiards' first frame (EXR tiles decoded to float in the render's time).
    OIIO::ImageCache* cache = impl_->ts->imagecache();
    for (int level = 0, w = spec.width, h = spec.height;;
         ++level, w = std::max(1, w / 2), h = std::max(1, h / 2)) {
        for (int y = 0; y < h; y += kTileSize)
            for (int x = 0; x < w; x += kTileSize)
                if (OIIO::ImageCache::Tile* tile = cache->get_tile(e.name, 0, level, x, y, 0))
                    cache->release_tile(tile);
        if (w == 1 && h == 1) break;
    }
    e.wrapS = oiioWrap(wrapS);
    e.wrapT = oiioWrap(wrapT);
    e.channels = channels;
    e.size = {spec.width, spec.height};
    return int(impl_->entries.size() - 1);
}

glm::vec4 TextureSet::lookup(int image, glm::vec2 st, float width) const {
    const Impl::Entry& e = impl_->entries[size_t(image)];
    OIIO::TextureOpt opt;
    opt.swrap = e.wrapS;
    opt.twrap = e.wrapT;
    // Bilinear within and between MIP levels (the default, smart bicubic, blurs two texels wide
    // when magnifying).
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    float out[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    // An isotropic footprint: the TextureSystem picks the MIP level and filters over it.
    bool ok = impl_->ts->texture(e.handle, impl_->ts->get_perthread_info(), opt, st.x, st.y, width, 0.0f,
                                 0.0f, width, e.channels, out);
    if (!ok) return glm::vec4(1.0f, 0.0f, 1.0f, 1.0f); // unreachable for a decoded image: magenta shows it
    return {out[0], out[1], out[2], out[3]};
}

size_t TextureSet::size() const {
    return impl_->entries.size();
}

glm::ivec2 TextureSet::resolution(int image) const {
    return impl_->entries[size_t(image)].size;
}

} // namespace drt
