// Output writers. Every file is written to a temporary name in its directory and renamed into
// place only when complete, so a failed or interrupted run never leaves a half-written file
// and never replaces an earlier good result with a partial one.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace rad {

struct ImageRGB {
  int width = 0, height = 0;
  std::vector<float> rgb;  // row 0 is the top of the image; linear radiance
};

// A file being written: write to tmpPath(), then commit() renames it to path. Without commit()
// the temporary file is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const std::string& tmpPath() const { return tmp_; }
  const std::string& path() const { return path_; }
  // Flushes the written data to disk (fsync), which commit() does too when not done before:
  // writers running side by side each sync their own file, so the syncs overlap.
  void sync();    // throws RuntimeError
  void commit();  // throws RuntimeError

 private:
  std::string path_, tmp_;
  bool synced_ = false, committed_ = false;
};

// Throws RuntimeError naming the file when the directory cannot be created or written.
void ensureWritableDirectory(const std::string& dir);

void writeTextAtomic(const std::string& path, const std::string& text);
// Float RGB, linear; the header names Rec.709 primaries and D65 white (linear sRGB).
void writeExr(AtomicFile& file, const ImageRGB& image);
// Tone-mapped to 8-bit sRGB. exposure <= 0 picks one from the image (log-average luminance).
std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, double exposure = 0.0);
// The view transform from exposed scene-linear radiance to a display value in [0, 1]:
// extended Reinhard on luminance (the default; keeps hue, white point from the image), or
// Khronos PBR Neutral (keeps base colours under neutral light, desaturates highlights).
enum class ViewTransform { Reinhard, PbrNeutral };
struct ViewTransformName {
  ViewTransform transform;
  const char* name;  // flag value and run.json
};
inline constexpr ViewTransformName kViewTransforms[] = {{ViewTransform::Reinhard, "reinhard"},
                                                        {ViewTransform::PbrNeutral, "pbr_neutral"}};
const char* toString(ViewTransform t);
// How the bake shows radiance (--exposure, --fixed-exposure, --view-transform).
struct DisplayOptions {
  double ev = 0.0;             // exposure compensation in stops: linear values x 2^ev before the transform
  bool fixedExposure = false;  // exposure 2^ev alone, not chosen from the image: two previews compare
  ViewTransform transform = ViewTransform::Reinhard;
};
// Fixed exposure: the scaled luminance Reinhard maps to white (two stops above display 1).
inline constexpr double kFixedWhite = 4.0;

// The tone map toneMapSrgb8 applies, chosen from an image, and applied to one linear colour:
// the display value, linear in [0, 1] (before sRGB encoding). Baked meshes use the image's.
struct ToneMap {
  double exposure = 1.0;
  double white = 1.0;  // scaled luminance that maps to 1 (Reinhard)
  ViewTransform transform = ViewTransform::Reinhard;
};
ToneMap chooseToneMap(const ImageRGB& image, double exposure = 0.0);
// Auto exposure (as above) times 2^ev, or 2^ev alone when fixed; the white point from the image
// at the auto exposure, or kFixedWhite when fixed. Default options: chooseToneMap(image).
ToneMap chooseToneMap(const ImageRGB& image, const DisplayOptions& display);
glm::vec3 toneMapLinear(const ToneMap& tm, const float* rgb);
std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, const ToneMap& tm);
// Khronos PBR Neutral (github.com/KhronosGroup/ToneMapping, 2024), on exposed linear sRGB; out
// clamped to [0, 1].
glm::vec3 pbrNeutral(glm::vec3 color);
void writePng(AtomicFile& file, int width, int height, const std::vector<uint8_t>& rgb8);
// The sRGB transfer function (IEC 61966-2-1), linear [0,1] -> encoded [0,1]; input clamped.
float linearToSrgb(float linear);

// A CSV cell: quoted (RFC 4180) when it holds a comma, a quote or a newline.
std::string csvField(const std::string& text);

// Readers, for tests and tools.
ImageRGB readExr(const std::string& path);
// The header's chromaticities (red, green, blue, white: x y each), or empty when it has none.
std::vector<float> readExrChromaticities(const std::string& path);
std::vector<uint8_t> readPng(const std::string& path, int& width, int& height);

}  // namespace rad
