// Writers: exact round trips, atomic replacement, directory checks and the tone mapper.
#include "output/output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "base/error.h"

namespace fs = std::filesystem;

namespace {

// A fresh directory under the system temp dir, removed with everything in it.
struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::temp_directory_path() / ("rad_output_test_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(counter++) + "_" + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
  size_t entries() const { return size_t(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeRaw(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

rad::ImageRGB uniform(int w, int h, float v) {
  rad::ImageRGB img{w, h, std::vector<float>(size_t(w) * h * 3, v)};
  return img;
}

// Reference sRGB encoding from IEC 61966-2-1, in double precision.
double srgbRef(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// EXR

TEST(Exr, RoundTripIsExactIncludingHdrAndTinyValues) {
  TempDir dir;
  rad::ImageRGB img;
  img.width = 5;
  img.height = 3;
  for (int i = 0; i < img.width * img.height * 3; ++i) img.rgb.push_back(0.001f * float(i * i) + 0.37f);
  // Values a HALF channel would clip (max 65504) or flush to zero/lose precision on.
  img.rgb[0] = 1e4f;
  img.rgb[1] = 1e-6f;
  img.rgb[2] = 123456.789f;
  img.rgb[3] = 0.0f;
  img.rgb[4] = 1.0f / 3.0f;
  const std::string path = dir.file("r.exr");
  {
    rad::AtomicFile f(path);
    rad::writeExr(f, img);
    f.commit();
  }
  const rad::ImageRGB back = rad::readExr(path);
  ASSERT_EQ(back.width, img.width);
  ASSERT_EQ(back.height, img.height);
  ASSERT_EQ(back.rgb.size(), img.rgb.size());
  for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(back.rgb[i], img.rgb[i]) << "float " << i;  // bit exact
  EXPECT_EQ(dir.entries(), 1u) << "no temporary file left beside the result";
}

TEST(Exr, RowZeroIsTheTop) {
  // Only a round trip can be checked here; together with INCREASING_Y (EXR's default) it
  // means row 0 is stored first, which viewers show at the top.
  TempDir dir;
  rad::ImageRGB img = uniform(2, 2, 0.0f);
  img.rgb[0] = 7.0f;  // top-left R
  const std::string path = dir.file("top.exr");
  rad::AtomicFile f(path);
  rad::writeExr(f, img);
  f.commit();
  const rad::ImageRGB back = rad::readExr(path);
  EXPECT_EQ(back.rgb[0], 7.0f);
  EXPECT_EQ(back.rgb[6], 0.0f);
}

TEST(Exr, WriteIntoMissingDirectoryNamesThePath) {
  TempDir dir;
  const std::string path = dir.file("missing/sub/r.exr");
  rad::AtomicFile f(path);
  try {
    rad::writeExr(f, uniform(2, 2, 1.0f));
    FAIL() << "expected RuntimeError";
  } catch (const rad::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(Exr, ReadOfNonExrThrows) {
  TempDir dir;
  writeRaw(dir.file("x.exr"), "not an exr file");
  EXPECT_THROW(rad::readExr(dir.file("x.exr")), rad::RuntimeError);
  EXPECT_THROW(rad::readExr(dir.file("absent.exr")), rad::RuntimeError);
}

// ---------------------------------------------------------------------------------------------
// PNG

TEST(Png, RoundTripIsExact) {
  TempDir dir;
  const int w = 17, h = 9;  // odd width: rows are not 4-byte aligned
  std::vector<uint8_t> rgb(size_t(w) * h * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = uint8_t((i * 37 + i / 7) & 0xff);
  const std::string path = dir.file("r.png");
  {
    rad::AtomicFile f(path);
    rad::writePng(f, w, h, rgb);
    f.commit();
  }
  int bw = 0, bh = 0;
  const std::vector<uint8_t> back = rad::readPng(path, bw, bh);
  EXPECT_EQ(bw, w);
  EXPECT_EQ(bh, h);
  EXPECT_EQ(back, rgb);
}

TEST(Png, LibpngErrorBecomesRuntimeErrorAndLeavesNoFile) {
  // A 0x0 image passes our size check (0 bytes) and is rejected by libpng's IHDR check, which
  // exercises the longjmp error path.
  TempDir dir;
  const std::string path = dir.file("empty.png");
  {
    rad::AtomicFile f(path);
    try {
      rad::writePng(f, 0, 0, {});
      FAIL() << "expected RuntimeError";
    } catch (const rad::RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(dir.entries(), 0u);
}

TEST(Png, WrongBufferSizeThrows) {
  TempDir dir;
  rad::AtomicFile f(dir.file("bad.png"));
  EXPECT_THROW(rad::writePng(f, 4, 4, std::vector<uint8_t>(10)), rad::RuntimeError);
}

TEST(Png, ReadOfNonPngThrows) {
  TempDir dir;
  writeRaw(dir.file("x.png"), "not a png");
  int w, h;
  EXPECT_THROW(rad::readPng(dir.file("x.png"), w, h), rad::RuntimeError);
}

// ---------------------------------------------------------------------------------------------
// AtomicFile, text, directories

TEST(AtomicFile, TempIsHiddenSiblingAndUnique) {
  rad::AtomicFile a("/some/dir/out.exr"), b("/some/dir/out.exr");
  EXPECT_EQ(fs::path(a.tmpPath()).parent_path(), fs::path("/some/dir"));
  EXPECT_EQ(fs::path(a.tmpPath()).filename().string().rfind(".out.exr.tmp.", 0), 0u) << a.tmpPath();
  EXPECT_NE(a.tmpPath(), b.tmpPath());
  EXPECT_EQ(a.path(), "/some/dir/out.exr");
}

TEST(AtomicFile, WithoutCommitLeavesOldFileAndNoTemp) {
  TempDir dir;
  const std::string path = dir.file("t.txt");
  writeRaw(path, "old");
  {
    rad::AtomicFile f(path);
    writeRaw(f.tmpPath(), "new");
    EXPECT_EQ(slurp(path), "old");
  }
  EXPECT_EQ(slurp(path), "old");
  EXPECT_EQ(dir.entries(), 1u) << "temporary file removed";
}

TEST(AtomicFile, WithoutCommitCreatesNothing) {
  TempDir dir;
  { rad::AtomicFile f(dir.file("n.txt")); writeRaw(f.tmpPath(), "partial"); }
  EXPECT_FALSE(fs::exists(dir.file("n.txt")));
  EXPECT_EQ(dir.entries(), 0u);
}

TEST(AtomicFile, CommitReplaces) {
  TempDir dir;
  const std::string path = dir.file("t.txt");
  writeRaw(path, "old");
  {
    rad::AtomicFile f(path);
    writeRaw(f.tmpPath(), "new");
    f.commit();
  }
  EXPECT_EQ(slurp(path), "new");
  EXPECT_EQ(dir.entries(), 1u);
}

TEST(AtomicFile, CommitWithNothingWrittenThrowsNamingPath) {
  TempDir dir;
  const std::string path = dir.file("never.txt");
  rad::AtomicFile f(path);
  try {
    f.commit();
    FAIL() << "expected RuntimeError";
  } catch (const rad::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(WriteText, WritesAndReplaces) {
  TempDir dir;
  const std::string path = dir.file("a.json");
  rad::writeTextAtomic(path, "{\"a\": 1}\n");
  EXPECT_EQ(slurp(path), "{\"a\": 1}\n");
  rad::writeTextAtomic(path, "");
  EXPECT_EQ(slurp(path), "");
  EXPECT_EQ(dir.entries(), 1u);
}

TEST(WriteText, FailureNamesPath) {
  TempDir dir;
  const std::string path = dir.file("nodir/a.json");
  try {
    rad::writeTextAtomic(path, "x");
    FAIL() << "expected RuntimeError";
  } catch (const rad::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(EnsureWritableDirectory, CreatesNestedDirectories) {
  TempDir dir;
  const std::string sub = dir.file("a/b/c");
  rad::ensureWritableDirectory(sub);
  EXPECT_TRUE(fs::is_directory(sub));
  EXPECT_TRUE(fs::is_empty(sub)) << "probe file removed";
  rad::ensureWritableDirectory(sub);  // existing directory is fine
}

TEST(EnsureWritableDirectory, PathUnderRegularFileThrowsNamingPath) {
  TempDir dir;
  writeRaw(dir.file("file"), "x");
  for (const std::string& bad : {dir.file("file"), dir.file("file/sub")}) {
    try {
      rad::ensureWritableDirectory(bad);
      FAIL() << "expected RuntimeError for " << bad;
    } catch (const rad::RuntimeError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(bad + ": cannot write output directory: ", 0), 0u) << msg;
    }
  }
}

TEST(EnsureWritableDirectory, ReadOnlyDirectoryThrows) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can write to read-only directories";
  TempDir dir;
  const std::string ro = dir.file("ro");
  fs::create_directory(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(rad::ensureWritableDirectory(ro), rad::RuntimeError);
  fs::permissions(ro, fs::perms::owner_all);
}

// ---------------------------------------------------------------------------------------------
// Tone mapping

TEST(Srgb, TransferFunctionMatchesStandard) {
  // Tolerance 1e-6: float evaluation of the same formula.
  for (double x : {0.0, 0.001, 0.0031308, 0.01, 0.18, 0.5, 0.9, 1.0})
    EXPECT_NEAR(rad::linearToSrgb(float(x)), srgbRef(x), 1e-6) << x;
  EXPECT_NEAR(rad::linearToSrgb(0.18f) * 255.0f, 117.65, 0.01);  // middle grey is code 118
  EXPECT_EQ(rad::linearToSrgb(-1.0f), 0.0f);
  EXPECT_NEAR(rad::linearToSrgb(5.0f), 1.0f, 1e-6);  // clamped to 1
  EXPECT_EQ(rad::linearToSrgb(std::numeric_limits<float>::quiet_NaN()), 0.0f);
}

TEST(ToneMap, BlackStaysBlack) {
  EXPECT_EQ(rad::toneMapSrgb8(uniform(4, 3, 0.0f)), std::vector<uint8_t>(36, 0));
  EXPECT_EQ(rad::toneMapSrgb8(uniform(4, 3, 0.0f), 2.0), std::vector<uint8_t>(36, 0));
}

TEST(ToneMap, UniformImageMapsToMiddleGrey) {
  // Auto exposure maps the log-average to 0.18; the white point is then max(1, 0.18) = 1, where
  // extended Reinhard is the identity, so every pixel is sRGB(0.18) = 118, whatever the radiance.
  for (float v : {1e-4f, 0.5f, 3.0f, 2e4f}) {
    const auto out = rad::toneMapSrgb8(uniform(8, 8, v));
    for (uint8_t b : out) ASSERT_NEAR(int(b), 118, 1) << "radiance " << v;
  }
  // Fixed exposure 1 on 0.18 gives the same.
  for (uint8_t b : rad::toneMapSrgb8(uniform(2, 2, 0.18f), 1.0)) EXPECT_NEAR(int(b), 118, 1);
}

TEST(ToneMap, MonotoneInRadiance) {
  // A grey ramp over six decades: each pixel must be at least as bright as the one before,
  // both with automatic and with a fixed exposure; and scaling an input pixel up at fixed
  // exposure never darkens it.
  rad::ImageRGB ramp{64, 1, {}};
  for (int i = 0; i < 64; ++i)
    for (int c = 0; c < 3; ++c) ramp.rgb.push_back(float(1e-3 * std::pow(10.0, 6.0 * i / 63.0)));
  for (double exposure : {0.0, 1.0, 0.01}) {
    const auto out = rad::toneMapSrgb8(ramp, exposure);
    for (int i = 1; i < 64; ++i) EXPECT_GE(out[3 * i], out[3 * (i - 1)]) << "pixel " << i << " exposure " << exposure;
    EXPECT_EQ(out[3 * 63], 255) << "brightest pixel reaches white";
  }
  uint8_t prev = 0;
  for (float v = 0.0f; v < 50.0f; v += 0.25f) {
    rad::ImageRGB img = uniform(2, 1, 1.0f);
    img.rgb[0] = img.rgb[1] = img.rgb[2] = v;
    const uint8_t now = rad::toneMapSrgb8(img, 0.5)[0];
    EXPECT_GE(now, prev) << v;
    prev = now;
  }
}

TEST(ToneMap, BrightEmitterDoesNotCrushDimRegion) {
  // 5% of the pixels are a 100x brighter emitter. The dim region must still read as mid grey
  // (8-bit value in [40, 220]) rather than near black, and the emitter as (nearly) white.
  rad::ImageRGB img = uniform(20, 20, 0.05f);
  for (int p = 0; p < 20; ++p)
    for (int c = 0; c < 3; ++c) img.rgb[3 * p + c] = 5.0f;
  const auto out = rad::toneMapSrgb8(img);
  const int dim = out[3 * 200];
  EXPECT_GE(dim, 40);
  EXPECT_LE(dim, 220);
  EXPECT_GE(int(out[0]), 250);

  // A tiny, extremely bright emitter (< 1% of the pixels, 1e4x) is left out of the average.
  rad::ImageRGB spot = uniform(20, 20, 0.05f);
  spot.rgb[0] = spot.rgb[1] = spot.rgb[2] = 500.0f;
  const auto outSpot = rad::toneMapSrgb8(spot);
  EXPECT_NEAR(int(outSpot[3 * 200]), 118, 3) << "dim region at middle grey";
  EXPECT_EQ(outSpot[0], 255);
}

TEST(ToneMap, KeepsHue) {
  // Scaling RGB by one luminance ratio keeps channel order and, below clipping, ratios.
  rad::ImageRGB img = uniform(1, 1, 0.0f);
  img.rgb = {0.2f, 0.1f, 0.05f};
  const auto out = rad::toneMapSrgb8(img, 1.0);
  EXPECT_GT(out[0], out[1]);
  EXPECT_GT(out[1], out[2]);
  EXPECT_GT(out[2], 0);
}

TEST(ToneMap, NonFiniteInputGivesNoGarbage) {
  // NaN, inf and negative pixels are caller bugs; they come out black and do not disturb the
  // exposure of the finite pixels (0.18 with exposure 1 -> 118).
  rad::ImageRGB img = uniform(4, 1, 0.18f);
  img.rgb[0] = std::numeric_limits<float>::quiet_NaN();
  img.rgb[1] = img.rgb[2] = std::numeric_limits<float>::quiet_NaN();
  img.rgb[3] = img.rgb[4] = img.rgb[5] = std::numeric_limits<float>::infinity();
  img.rgb[6] = img.rgb[7] = img.rgb[8] = -1.0f;
  for (double exposure : {0.0, 1.0}) {
    const auto out = rad::toneMapSrgb8(img, exposure);
    ASSERT_EQ(out.size(), 12u);
    for (int i = 0; i < 9; ++i) EXPECT_EQ(out[i], 0) << i;
    for (int i = 9; i < 12; ++i) EXPECT_NEAR(int(out[i]), 118, 1) << i;
  }
}

TEST(Exr, HeaderNamesRec709PrimariesAndD65) {
  // radiance.exr is linear sRGB: Rec. 709 primaries, D65 white (ITU-R BT.709-6, table 1), within
  // the float precision of the header's values.
  const fs::path path = fs::temp_directory_path() / ("radiosity_chroma_" + std::to_string(::getpid()) + ".exr");
  {
    rad::AtomicFile f(path.string());
    rad::writeExr(f, uniform(2, 2, 0.5f));
    f.commit();
  }
  const std::vector<float> c = rad::readExrChromaticities(path.string());
  ASSERT_EQ(c.size(), 8u);
  const float rec709[8] = {0.640f, 0.330f, 0.300f, 0.600f, 0.150f, 0.060f, 0.3127f, 0.3290f};
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(c[i], rec709[i], 1e-4) << i;
  fs::remove(path);
}

TEST(ToneMap, DefaultDisplayOptionsAreTheAutoExposureBitForBit) {
  // The default --exposure 0, auto, reinhard must give exactly the preview the bake always gave.
  rad::ImageRGB img = uniform(8, 8, 0.1f);
  for (int i = 0; i < 64 * 3; ++i) img.rgb[i] = float(0.01 + 0.05 * (i % 17));
  EXPECT_EQ(rad::toneMapSrgb8(img), rad::toneMapSrgb8(img, rad::chooseToneMap(img, rad::DisplayOptions{})));
}

TEST(ToneMap, PlusOneEvDoublesLinearValuesBeforeTheTransform) {
  // +1 EV maps x exactly as 0 EV maps 2x: in auto mode (the white point stays the image's) and in
  // fixed mode, for both view transforms. Tolerance: float rounding of the scaled luminance.
  rad::ImageRGB img = uniform(16, 1, 0.0f);
  for (int i = 0; i < 16; ++i) img.rgb[3 * i] = 0.02f * float(i + 1), img.rgb[3 * i + 1] = 0.01f * float(i), img.rgb[3 * i + 2] = 0.03f;
  for (rad::ViewTransform t : {rad::ViewTransform::Reinhard, rad::ViewTransform::PbrNeutral})
    for (bool fixed : {false, true}) {
      const rad::ToneMap tm0 = rad::chooseToneMap(img, rad::DisplayOptions{0.0, fixed, t});
      const rad::ToneMap tm1 = rad::chooseToneMap(img, rad::DisplayOptions{1.0, fixed, t});
      EXPECT_DOUBLE_EQ(tm1.exposure, 2.0 * tm0.exposure);
      EXPECT_EQ(tm1.white, tm0.white);
      for (int i = 0; i < 16; ++i) {
        const float* x = &img.rgb[3 * i];
        const float twice[3] = {2 * x[0], 2 * x[1], 2 * x[2]};
        const glm::vec3 a = rad::toneMapLinear(tm1, x), b = rad::toneMapLinear(tm0, twice);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-6) << "pixel " << i << " fixed " << fixed;
      }
    }
  // Fixed exposure does not depend on the image: 2^EV, white kFixedWhite.
  const rad::ToneMap fixed = rad::chooseToneMap(img, rad::DisplayOptions{-2.0, true, rad::ViewTransform::Reinhard});
  EXPECT_EQ(fixed.exposure, 0.25);
  EXPECT_EQ(fixed.white, rad::kFixedWhite);
}

TEST(ToneMap, PbrNeutralMatchesKhronosReference) {
  // The formulas of the Khronos reference (KhronosGroup/ToneMapping, PBR Neutral): below the start of
  // compression (peak < 0.76) colours only lose the 0.04 offset; black stays black; bright
  // values approach 1 and stay in order; the result never leaves [0, 1].
  const glm::vec3 mid = rad::pbrNeutral(glm::vec3(0.5f, 0.3f, 0.2f));
  EXPECT_NEAR(mid.r, 0.46f, 1e-6);
  EXPECT_NEAR(mid.g, 0.26f, 1e-6);
  EXPECT_NEAR(mid.b, 0.16f, 1e-6);
  EXPECT_EQ(rad::pbrNeutral(glm::vec3(0.0f)), glm::vec3(0.0f));
  // A small minimum channel: offset x - 6.25 x^2 (0.05 -> 0.034375).
  EXPECT_NEAR(rad::pbrNeutral(glm::vec3(0.5f, 0.05f, 0.05f)).r, 0.5f - 0.034375f, 1e-6);
  // Peak 100 - 0.04: newPeak = 1 - 0.24^2 / (99.96 + 0.24 - 0.76), slightly under 1.
  const glm::vec3 hot = rad::pbrNeutral(glm::vec3(100.0f));
  EXPECT_NEAR(hot.r, 1.0f - 0.0576f / 99.44f, 1e-6);
  float prev = 0.0f;
  for (float v = 0.0f; v < 20.0f; v += 0.05f) {
    const float out = rad::pbrNeutral(glm::vec3(v, 0.5f * v, 0.1f * v)).r;
    EXPECT_GE(out, prev - 1e-6f) << v;
    EXPECT_LE(out, 1.0f);
    prev = out;
  }
}
