#include "output/output.h"

#include <fcntl.h>
#include <png.h>
#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStdIO.h>
#include <OpenEXR/ImfThreading.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <system_error>
#include <thread>

#include <glm/common.hpp>

#include "base/error.h"

namespace fs = std::filesystem;

namespace rad {

namespace {

std::string errnoText(int err) { return std::strerror(err); }

// "<dir>/.<name>.tmp.<pid>.<n>": same directory as the target (so rename is atomic), hidden,
// and unique across processes and across AtomicFiles of one process.
std::string uniqueSibling(const std::string& path, const char* kind) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const std::string name = "." + p.filename().string() + "." + kind + "." + std::to_string(::getpid()) +
                           "." + std::to_string(counter++);
  return (p.parent_path() / name).string();
}

size_t expectedSize(int width, int height) {
  return width > 0 && height > 0 ? size_t(width) * size_t(height) * 3 : 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// AtomicFile

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(uniqueSibling(path_, "tmp")) {}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(tmp_, ec);  // may not exist if nothing was written; never throws
  }
}

void AtomicFile::sync() {
  // A read-only descriptor is enough for fsync on Linux.
  const int fd = ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw RuntimeError(path_ + ": cannot open temporary file " + tmp_ + ": " + errnoText(errno));
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    throw RuntimeError(path_ + ": cannot sync temporary file " + tmp_ + ": " + errnoText(err));
  }
  ::close(fd);
  synced_ = true;
}

void AtomicFile::commit() {
  if (committed_) throw RuntimeError(path_ + ": already committed");
  // Flush the data to disk before the rename so a crash cannot leave the final name pointing
  // at an empty file.
  if (!synced_) sync();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw RuntimeError(path_ + ": cannot rename " + tmp_ + " into place: " + errnoText(errno));
  committed_ = true;
}

// ---------------------------------------------------------------------------------------------
// Directories and text

void ensureWritableDirectory(const std::string& dirArg) {
  const std::string dir = dirArg.empty() ? std::string(".") : dirArg;
  auto fail = [&](const std::string& reason) {
    throw RuntimeError(dir + ": cannot write output directory: " + reason);
  };
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(ec.message());
  if (!fs::is_directory(dir, ec)) fail(ec ? ec.message() : "not a directory");
  // access(W_OK) lies on read-only mounts and under some ACLs; creating a file does not.
  const std::string probe = uniqueSibling((fs::path(dir) / "probe").string(), "probe");
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail(errnoText(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

void writeTextAtomic(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  std::FILE* f = std::fopen(file.tmpPath().c_str(), "wb");
  if (!f) throw RuntimeError(path + ": cannot create: " + errnoText(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  int err = written ? 0 : errno;
  if (std::fclose(f) != 0 && err == 0) err = errno;
  if (!written || err != 0) throw RuntimeError(path + ": cannot write: " + errnoText(err ? err : EIO));
  file.commit();
}

// ---------------------------------------------------------------------------------------------
// OpenEXR: three 32-bit FLOAT channels, so HDR values are stored exactly.

void writeExr(AtomicFile& file, const ImageRGB& image) {
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != expectedSize(image.width, image.height))
    throw RuntimeError(file.path() + ": cannot write EXR: bad image size " + std::to_string(image.width) +
                       "x" + std::to_string(image.height) + " with " + std::to_string(image.rgb.size()) +
                       " floats");
  try {
    // Line blocks are compressed on all cores (OpenEXR's own thread pool); the file's bytes
    // do not depend on the thread count.
    static std::once_flag threads;
    std::call_once(threads, [] { Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency()))); });
    Imf::Header header(image.width, image.height);  // INCREASING_Y: first row is the top
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
    Imf::addChromaticities(header, Imf::Chromaticities());  // the default: Rec.709 primaries, D65
    const size_t xs = 3 * sizeof(float), ys = xs * size_t(image.width);
    Imf::FrameBuffer fb;
    const float* base = image.rgb.data();
    fb.insert("R", Imf::Slice::Make(Imf::FLOAT, base + 0, header.dataWindow(), xs, ys));
    fb.insert("G", Imf::Slice::Make(Imf::FLOAT, base + 1, header.dataWindow(), xs, ys));
    fb.insert("B", Imf::Slice::Make(Imf::FLOAT, base + 2, header.dataWindow(), xs, ys));
    // Our own stream: OutputFile's destructor writes the line offsets and swallows errors, and
    // the final buffer flush happens after it, so only checking the stream afterwards catches a
    // full disk.
    std::ofstream os(file.tmpPath(), std::ios::binary | std::ios::trunc);
    if (!os) throw RuntimeError(file.path() + ": cannot write EXR: " + errnoText(errno));
    {
      Imf::StdOFStream stream(os, file.tmpPath().c_str());
      Imf::OutputFile out(stream, header);
      out.setFrameBuffer(fb);
      out.writePixels(image.height);
    }
    os.close();
    if (!os) throw RuntimeError(file.path() + ": cannot write EXR: " + errnoText(errno ? errno : EIO));
  } catch (const RuntimeError&) {
    throw;
  } catch (const std::exception& e) {  // Iex::BaseExc derives from std::exception
    throw RuntimeError(file.path() + ": cannot write EXR: " + e.what());
  }
}

ImageRGB readExr(const std::string& path) {
  try {
    Imf::InputFile in(path.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    for (const char* c : {"R", "G", "B"})
      if (!in.header().channels().findChannel(c))
        throw RuntimeError(path + ": cannot read EXR: no channel " + c);
    ImageRGB image;
    image.width = dw.max.x - dw.min.x + 1;
    image.height = dw.max.y - dw.min.y + 1;
    image.rgb.assign(expectedSize(image.width, image.height), 0.0f);
    const size_t xs = 3 * sizeof(float), ys = xs * size_t(image.width);
    Imf::FrameBuffer fb;
    float* base = image.rgb.data();
    fb.insert("R", Imf::Slice::Make(Imf::FLOAT, base + 0, dw, xs, ys));
    fb.insert("G", Imf::Slice::Make(Imf::FLOAT, base + 1, dw, xs, ys));
    fb.insert("B", Imf::Slice::Make(Imf::FLOAT, base + 2, dw, xs, ys));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const RuntimeError&) {
    throw;
  } catch (const std::exception& e) {
    throw RuntimeError(path + ": cannot read EXR: " + e.what());
  }
}

std::vector<float> readExrChromaticities(const std::string& path) {
  try {
    Imf::InputFile in(path.c_str());
    if (!Imf::hasChromaticities(in.header())) return {};
    const Imf::Chromaticities& c = Imf::chromaticities(in.header());
    return {c.red.x, c.red.y, c.green.x, c.green.y, c.blue.x, c.blue.y, c.white.x, c.white.y};
  } catch (const std::exception& e) {
    throw RuntimeError(path + ": cannot read EXR: " + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Tone mapping

float linearToSrgb(float linear) {
  const float x = std::isfinite(linear) ? std::clamp(linear, 0.0f, 1.0f) : 0.0f;
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

// Exposure e maps the log-average luminance to middle grey 0.18; then the extended Reinhard
// operator Ld = L (1 + L / Lw^2) / (1 + L) on scaled luminance L, with white Lw (the 99.5th
// percentile, >= 1) mapping to 1. RGB is scaled by Ld / L, which keeps hue, then clamped.
namespace {
double channel(double v) { return std::isfinite(v) && v > 0.0 ? v : 0.0; }  // else a caller bug: black
double luminance(const float* rgb) { return 0.2126 * channel(rgb[0]) + 0.7152 * channel(rgb[1]) + 0.0722 * channel(rgb[2]); }
}  // namespace

ToneMap chooseToneMap(const ImageRGB& image, double exposure) {
  const size_t n = size_t(std::max(image.width, 0)) * size_t(std::max(image.height, 0));
  if (image.rgb.size() < n * 3) throw RuntimeError("toneMapSrgb8: image data smaller than its size");
  std::vector<double> lum;  // positive luminances only: black background says nothing
  lum.reserve(n);
  for (size_t p = 0; p < n; ++p)
    if (double l = luminance(&image.rgb[3 * p]); l > 0.0 && std::isfinite(l)) lum.push_back(l);
  if (lum.empty()) return {exposure > 0.0 ? exposure : 1.0, 1.0};
  if (!(exposure > 0.0)) {
    // Leave out the brightest 1% (emitters) so they do not darken the rest of the scene.
    const size_t keep = lum.size() - lum.size() / 100;
    std::nth_element(lum.begin(), lum.begin() + (keep - 1), lum.end());
    double sumLog = 0.0;
    for (size_t i = 0; i < keep; ++i) sumLog += std::log(lum[i]);
    exposure = 0.18 / std::exp(sumLog / double(keep));
  }
  const size_t whiteIdx = size_t(0.995 * double(lum.size() - 1));
  std::nth_element(lum.begin(), lum.begin() + whiteIdx, lum.end());
  return {exposure, std::max(1.0, lum[whiteIdx] * exposure)};
}

const char* toString(ViewTransform t) {
  for (const ViewTransformName& v : kViewTransforms)
    if (v.transform == t) return v.name;
  return "unknown";
}

ToneMap chooseToneMap(const ImageRGB& image, const DisplayOptions& d) {
  const double scale = std::exp2(d.ev);
  ToneMap tm = chooseToneMap(image, d.fixedExposure ? scale : 0.0);
  if (d.fixedExposure) tm.white = kFixedWhite;
  else if (d.ev != 0.0) tm.exposure *= scale;  // the white point stays where the image put it
  tm.transform = d.transform;
  return tm;
}

glm::vec3 pbrNeutral(glm::vec3 color) {
  constexpr float startCompression = 0.8f - 0.04f, desaturation = 0.15f;
  const float x = std::min(color.r, std::min(color.g, color.b));
  const float offset = x < 0.08f ? x - 6.25f * x * x : 0.04f;
  color -= offset;
  const float peak = std::max(color.r, std::max(color.g, color.b));
  if (peak < startCompression) return glm::clamp(color, 0.0f, 1.0f);
  constexpr float d = 1.0f - startCompression;
  const float newPeak = 1.0f - d * d / (peak + d - startCompression);
  color *= newPeak / peak;
  const float g = 1.0f - 1.0f / (desaturation * (peak - newPeak) + 1.0f);
  return glm::clamp(color * (1.0f - g) + glm::vec3(newPeak * g), 0.0f, 1.0f);
}

glm::vec3 toneMapLinear(const ToneMap& tm, const float* rgb) {
  if (tm.transform == ViewTransform::PbrNeutral) {
    glm::vec3 exposed;
    for (int c = 0; c < 3; ++c) exposed[c] = float(channel(rgb[c]) * tm.exposure);
    return pbrNeutral(exposed);
  }
  const double l = luminance(rgb) * tm.exposure;
  if (!(l > 0.0) || !std::isfinite(l)) return glm::vec3(0.0f);
  const double ld = l * (1.0 + l / (tm.white * tm.white)) / (1.0 + l);
  const double scale = tm.exposure * ld / l;
  glm::vec3 out;
  for (int c = 0; c < 3; ++c) out[c] = float(std::min(1.0, channel(rgb[c]) * scale));
  return out;
}

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string q = "\"";
  for (char ch : text) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, double exposure) {
  return toneMapSrgb8(image, chooseToneMap(image, exposure));
}

std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, const ToneMap& tm) {
  const size_t n = size_t(std::max(image.width, 0)) * size_t(std::max(image.height, 0));
  if (image.rgb.size() < n * 3) throw RuntimeError("toneMapSrgb8: image data smaller than its size");
  std::vector<uint8_t> out(n * 3, 0);
  for (size_t p = 0; p < n; ++p) {
    const glm::vec3 mapped = toneMapLinear(tm, &image.rgb[3 * p]);
    for (int c = 0; c < 3; ++c) out[3 * p + c] = uint8_t(std::lround(linearToSrgb(mapped[c]) * 255.0f));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// PNG

namespace {

struct PngError {
  char message[256] = "unknown libpng error";
};

// libpng reports errors by calling this and never returning; longjmp back to setjmp in
// writePng, whose frame holds only trivially destructible locals between the two.
[[noreturn]] void pngErrorFn(png_structp png, png_const_charp msg) {
  auto* err = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(err->message, sizeof err->message, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}

void pngWarningFn(png_structp, png_const_charp) {}

// Returns nullptr on success, else a message. Kept free of C++ objects so longjmp is safe.
const char* writePngFile(std::FILE* f, int width, int height, const uint8_t* rgb, PngError& err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, pngErrorFn, pngWarningFn);
  if (!png) return "cannot create libpng write struct";
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return "cannot create libpng info struct";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return err.message;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  // One filter (Up) and zlib level 4 instead of trying every filter at level 6: a 512 x 512
  // preview is written in 60% of the time for 12% more bytes (measured: 0.115 -> 0.085 s of
  // all outputs, 114 -> 127 KB).
  png_set_filter(png, 0, PNG_FILTER_UP);
  png_set_compression_level(png, 4);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, rgb + size_t(y) * size_t(width) * 3);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return nullptr;
}

}  // namespace

void writePng(AtomicFile& file, int width, int height, const std::vector<uint8_t>& rgb8) {
  // A zero or negative size is left to libpng to reject, through its error path.
  if (rgb8.size() != expectedSize(width, height))
    throw RuntimeError(file.path() + ": cannot write PNG: " + std::to_string(rgb8.size()) +
                       " bytes for a " + std::to_string(width) + "x" + std::to_string(height) + " RGB image");
  std::FILE* f = std::fopen(file.tmpPath().c_str(), "wb");
  if (!f) throw RuntimeError(file.path() + ": cannot write PNG: " + errnoText(errno));
  PngError err;
  const char* failure = writePngFile(f, std::max(width, 0), std::max(height, 0), rgb8.data(), err);
  std::string reason = failure ? failure : "";
  if (std::fflush(f) != 0 && reason.empty()) reason = errnoText(errno);
  if (std::fclose(f) != 0 && reason.empty()) reason = errnoText(errno);
  if (!reason.empty()) throw RuntimeError(file.path() + ": cannot write PNG: " + reason);
}

std::vector<uint8_t> readPng(const std::string& path, int& width, int& height) {
  png_image image;  // the simplified API handles libpng's errors itself
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    throw RuntimeError(path + ": cannot read PNG: " + image.message);
  image.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) {
    const std::string msg = image.message;
    png_image_free(&image);
    throw RuntimeError(path + ": cannot read PNG: " + msg);
  }
  width = int(image.width);
  height = int(image.height);
  return rgb;
}

}  // namespace rad
