// compute/ floor: device choice logic (no GPU needed) and the form-factor kernels on the
// default device (lavapipe in CI) against a CPU accumulation of the same item buffers.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "context.h"
#include "ff_kernels.h"
#include "formfactor/hemicube.h"
#include "resources.h"
#include "vk_check.h"

using namespace rad;
using namespace rad::vk;

TEST(DeviceChoice, AutoPrefersDiscreteThenIntegratedThenCpu) {
  std::vector<Candidate> d = {{"llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU, {}},
                              {"igpu", VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU, {}},
                              {"dgpu", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, {}}};
  std::string why;
  EXPECT_EQ(chooseDevice(d, "auto", why), 2);
  d[2].missing = {"no shaderBufferInt64Atomics"};
  EXPECT_EQ(chooseDevice(d, "auto", why), 1);
  EXPECT_EQ(chooseDevice(d, "cpu", why), 0);
  EXPECT_EQ(chooseDevice(d, "gpu", why), 1);
  EXPECT_EQ(chooseDevice(d, "0", why), 0);
}

TEST(DeviceChoice, FailureListsEveryDeviceAndWhy) {
  std::vector<Candidate> d = {{"llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU, {}},
                              {"old gpu", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, {"Vulkan 1.1 < 1.3"}}};
  std::string why;
  EXPECT_EQ(chooseDevice(d, "gpu", why), -1);
  EXPECT_NE(why.find("llvmpipe (CPU): usable"), std::string::npos) << why;
  EXPECT_NE(why.find("old gpu (discrete GPU): Vulkan 1.1 < 1.3"), std::string::npos) << why;
  EXPECT_EQ(chooseDevice(d, "1", why), -1);
  EXPECT_EQ(chooseDevice(d, "7", why), -1);
  EXPECT_NE(why.find("no device with that index"), std::string::npos) << why;
  EXPECT_EQ(chooseDevice({}, "auto", why), -1);
  EXPECT_NE(why.find("no Vulkan devices found"), std::string::npos);
}

TEST(DeviceChoice, BadRequestIsAnInputError) { EXPECT_THROW(createContext("fastest"), InputError); }

TEST(HemicubeWeights, SumToExactlyOneAndMatchTheAnalyticSum) {
  for (int R : {2, 16, 64, 256}) {
    std::vector<uint64_t> w = fixedPointWeights(R);
    uint64_t total = 0;
    for (size_t i = 0; i < w.size(); ++i) total += w[i] * (i < size_t(R) * R ? 1 : 4);
    EXPECT_EQ(total, uint64_t(kFixedPointOne)) << "R=" << R;
  }
  // Unnormalised, the discrete delta form factors approach the hemisphere's 1 as R grows
  // (midpoint rule: error O(1/R^2)); at R = 256 within 1e-4.
  const int R = 256;
  double sum = 0.0;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < R; ++c) sum += deltaFormFactorTop(R, c, r);
  for (int r = 0; r < R / 2; ++r)
    for (int c = 0; c < R; ++c) sum += 4 * deltaFormFactorSide(R, c, r);
  EXPECT_NEAR(sum, 1.0, 1e-4);
}

class Kernels : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ctx_ = createContext("auto").release(); }
  static void TearDownTestSuite() {
    delete ctx_;
    ctx_ = nullptr;
  }
  static Context* ctx_;
};
Context* Kernels::ctx_ = nullptr;

// Fills an item-buffer image with ids (5 layers per shooter), runs the kernels, reads rows.
static std::vector<SparseRow> runKernels(const Context& ctx, uint32_t R, uint32_t N, uint32_t shooters,
                                         const std::vector<uint32_t>& ids) {
  Image img = createImage(ctx, VK_FORMAT_R32_UINT, R, R, 5 * shooters,
                          VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
  Buffer staging = createBuffer(ctx, ids.size() * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, Memory::Upload);
  std::memcpy(staging.mapped, ids.data(), ids.size() * 4);
  std::vector<uint64_t> w = fixedPointWeights(int(R));
  std::vector<SparseRow> rows(shooters);
  {
    FormFactorKernels k(ctx, R, N, shooters, img.view, w);
    Submission s = createSubmission(ctx);
    for (int repeat = 0; repeat < 2; ++repeat) {  // twice: compaction must leave the rows cleared
      begin(ctx, s);
      initLayout(s.cmd, img, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL);
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 5 * shooters};
      region.imageExtent = {R, R, 1};
      vkCmdCopyBufferToImage(s.cmd, staging.buffer, img.image, VK_IMAGE_LAYOUT_GENERAL, 1, &region);
      barrier(s.cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
              VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
      k.record(s.cmd, shooters);
      submitAndWait(ctx, s);
      k.readRows(rows);
    }
  }
  return rows;
}

TEST_F(Kernels, DeviceRowsEqualCpuAccumulationOfTheSameItemBuffers) {
  // Random blobs of ids, with empty pixels, over 3 shooters; the CPU sums the analytic delta
  // form factors in double. The device sums 2^-40 fixed-point weights: each pixel is off by
  // at most 2^-41, so rows agree within 1e-6 (the bound) by a wide margin.
  const uint32_t R = 64, N = 50, shooters = 3;
  std::mt19937 rng(7);
  std::vector<uint32_t> ids(size_t(5) * shooters * R * R);
  for (size_t i = 0; i < ids.size(); ++i) {
    uint32_t blob = uint32_t((i / 37) * 2654435761u % 61);
    ids[i] = blob < N ? blob : kNoElement;
  }
  std::vector<SparseRow> rows = runKernels(*ctx_, R, N, shooters, ids);
  for (uint32_t s = 0; s < shooters; ++s) {
    std::vector<double> ref(N, 0.0);
    double analyticTotal = 0.0;
    for (int face = 0; face < 5; ++face)
      for (uint32_t r = 0; r < R; ++r)
        for (uint32_t c = 0; c < R; ++c) {
          if (face > 0 && r >= R / 2) continue;
          double w = face == 0 ? deltaFormFactorTop(R, c, r) : deltaFormFactorSide(R, c, r);
          analyticTotal += w;
          uint32_t id = ids[((size_t(s) * 5 + face) * R + r) * R + c];
          if (id < N) ref[id] += w;
        }
    std::vector<double> got(N, 0.0);
    for (size_t k = 0; k < rows[s].element.size(); ++k) {
      if (k) {
        EXPECT_LT(rows[s].element[k - 1], rows[s].element[k]) << "rows are sorted by element";
      }
      got[rows[s].element[k]] = rows[s].factor[k];
    }
    for (uint32_t e = 0; e < N; ++e) EXPECT_NEAR(got[e], ref[e] / analyticTotal, 1e-6) << "shooter " << s << " element " << e;
  }
}

TEST_F(Kernels, FullCoverageRowSumsToOne) {
  // Every pixel names an element: the row is the whole hemisphere, 1 within 1e-6 (float rounding
  // of each entry; the fixed-point sum is exactly 2^40).
  const uint32_t R = 32, N = 7;
  std::vector<uint32_t> ids(size_t(5) * R * R);
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = uint32_t(i % N);
  std::vector<SparseRow> rows = runKernels(*ctx_, R, N, 1, ids);
  EXPECT_NEAR(rows[0].sum(), 1.0, 1e-6);
}

TEST_F(Kernels, RowsAreTheExactFixedPointSumsAtAnyResolution) {
  // The accumulation kernel sums runs of neighbouring pixels that show one element before one
  // atomic, over half layers (FF_RUN pixels an invocation): an integer sum in any grouping, so
  // each entry is exactly the host's sum of the same fixed-point weights, also where R is no
  // multiple of the runs or tiles (R = 36: side faces 18 rows, runs cut at the row's end).
  const uint32_t R = 36, N = 40, shooters = 2;
  std::mt19937 rng(11);
  std::vector<uint32_t> ids(size_t(5) * shooters * R * R);
  uint32_t id = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (rng() % 5 == 0) id = uint32_t(rng() % (N + 8));  // runs of about 5 pixels, some empty
    ids[i] = id < N ? id : kNoElement;
  }
  std::vector<SparseRow> rows = runKernels(*ctx_, R, N, shooters, ids);
  const std::vector<uint64_t> w = fixedPointWeights(int(R));
  for (uint32_t s = 0; s < shooters; ++s) {
    std::vector<uint64_t> sum(N, 0);
    for (uint32_t face = 0; face < 5; ++face)
      for (uint32_t r = 0; r < (face ? R / 2 : R); ++r)
        for (uint32_t c = 0; c < R; ++c) {
          const uint32_t e = ids[((size_t(s) * 5 + face) * R + r) * R + c];
          if (e < N) sum[e] += w[(face ? R * R : 0) + r * R + c];
        }
    std::vector<float> got(N, 0.0f);
    for (size_t k = 0; k < rows[s].element.size(); ++k) got[rows[s].element[k]] = rows[s].factor[k];
    for (uint32_t e = 0; e < N; ++e)
      EXPECT_EQ(got[e], float(sum[e]) * (1.0f / 1099511627776.0f)) << "shooter " << s << " element " << e;
  }
}
