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
  void commit();  // throws RuntimeError

 private:
  std::string path_, tmp_;
  bool committed_ = false;
};

// Throws RuntimeError naming the file when the directory cannot be created or written.
void ensureWritableDirectory(const std::string& dir);

void writeTextAtomic(const std::string& path, const std::string& text);
void writeExr(AtomicFile& file, const ImageRGB& image);  // float RGB, linear
// Tone-mapped to 8-bit sRGB. exposure <= 0 picks one from the image (log-average luminance).
std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, double exposure = 0.0);
// The tone map toneMapSrgb8 applies, chosen from an image, and applied to one linear colour:
// the display value, linear in [0, 1] (before sRGB encoding). Baked meshes use the image's.
struct ToneMap {
  double exposure = 1.0;
  double white = 1.0;  // scaled luminance that maps to 1
};
ToneMap chooseToneMap(const ImageRGB& image, double exposure = 0.0);
glm::vec3 toneMapLinear(const ToneMap& tm, const float* rgb);
// The image through a given tone map (the lightmap uses the camera view's), to 8-bit sRGB.
std::vector<uint8_t> toneMapSrgb8(const ImageRGB& image, const ToneMap& tm);
void writePng(AtomicFile& file, int width, int height, const std::vector<uint8_t>& rgb8);
// The sRGB transfer function (IEC 61966-2-1), linear [0,1] -> encoded [0,1]; input clamped.
float linearToSrgb(float linear);

// A CSV cell: quoted (RFC 4180) when it holds a comma, a quote or a newline.
std::string csvField(const std::string& text);

// Readers, for tests and tools.
ImageRGB readExr(const std::string& path);
std::vector<uint8_t> readPng(const std::string& path, int& width, int& height);

}  // namespace rad
