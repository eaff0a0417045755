// compute/'s owners (compute/unique.h) cannot leak: a constructor that throws halfway leaves no
// Vulkan object behind. The creation-failure hook makes the n-th creation fail, for every n up
// to the number a HemicubeSource (with its mesh, culler and kernels) or a camera view makes,
// and the owners' per-kind live counts must come back to where they started each time. Also
// the CPU-only batch planner, the fault-injection spelling and the device-side sample sums.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "base/error.h"
#include "batch_plan.h"
#include "camera_view.h"
#include "hemicube_source.h"
#include "light_source.h"
#include "mesh/geometry.h"
#include "resources.h"
#include "scene/scene.h"
#include "unique.h"
#include "vk_check.h"

#include "raster/raster_device.h"
#include "test_support.h"

using namespace rad;
using testing_support::scenePath;

namespace {

struct Counts {
  int64_t live[int(vk::Kind::Count)];
};
Counts liveNow() {
  Counts c;
  for (int k = 0; k < int(vk::Kind::Count); ++k) c.live[k] = vk::liveObjects(vk::Kind(k));
  return c;
}
// The kinds whose live count differs from `before`, for the failure message.
std::string leaked(const Counts& before) {
  std::string out;
  Counts now = liveNow();
  for (int k = 0; k < int(vk::Kind::Count); ++k)
    if (now.live[k] != before.live[k])
      out += std::string(vk::kindName(vk::Kind(k))) + " " + std::to_string(now.live[k] - before.live[k]) + "; ";
  return out;
}

// Runs make() with the n-th creation failing for n = 1, 2, ... until make() no longer throws;
// returns the number of creations it takes. Every failure must throw vk::DeviceError (the
// injected VK_ERROR_OUT_OF_DEVICE_MEMORY, named with its call) and leave nothing alive.
template <class Make>
int failEveryCreation(const char* what, Make make) {
  const Counts before = liveNow();
  for (int n = 1; n < 500; ++n) {
    vk::failCreationAfter(n);
    bool threw = false;
    try {
      make();
    } catch (const vk::DeviceError& e) {
      threw = true;
      EXPECT_EQ(e.result, VK_ERROR_OUT_OF_DEVICE_MEMORY);
      EXPECT_NE(std::string(e.what()).find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << e.what();
    }
    vk::failCreationAfter(0);
    EXPECT_EQ(leaked(before), "") << what << ": creation " << n << " failed";
    if (!threw) return n - 1;
  }
  ADD_FAILURE() << what << ": still failing after 500 creations";
  return 0;
}

}  // namespace

TEST(Owners, AHemicubeSourceThatThrowsAtAnyCreationLeavesNoVulkanObjectBehind) {
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 200}, {"solver.element_size", 100}});
  Geometry geo = buildGeometry(scene);
  for (bool cull : {false, true}) {
    HemicubeOptions ho;
    ho.resolution = 16;
    ho.cull = cull;
    ho.keepItems = true;  // the item readback buffer too
    ho.samples = 2;       // and the sample-summing compaction kernel
    int made = failEveryCreation("HemicubeSource", [&] { HemicubeSource source(device(), geo, ho); });
    std::printf("HemicubeSource (cull %d): %d creations, each made to fail once\n", int(cull), made);
    EXPECT_GT(made, 20);  // buffers, images, views, memory, layouts, pipelines, pools, fences...
  }
}

TEST(Owners, ALightRasterThatThrowsAtAnyCreationOrShotLeavesNoVulkanObjectBehind) {
  Scene scene = loadScene(scenePath("cornell_box_point_light.json"), {{"solver.patch_size", 200}, {"solver.element_size", 100}});
  Geometry geo = buildGeometry(scene);
  LightRasterOptions lo;
  lo.resolution = 16;
  lo.keepItems = true;  // the item readback buffer too
  int made = failEveryCreation("LightRaster", [&] { LightRaster(device(), geo, lo).perElement(scene.lights); });
  EXPECT_GT(made, 20);
}

TEST(Owners, ACameraViewThatThrowsAtAnyCreationLeavesNoVulkanObjectBehind) {
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 200}, {"solver.element_size", 100}});
  Geometry geo = buildGeometry(scene);
  std::vector<glm::dvec3> radiance(geo.vertices.size(), glm::dvec3(0.5));
  ASSERT_TRUE(scene.camera.has_value());
  Camera cam = *scene.camera;
  cam.width = 16;
  cam.height = 16;
  int made = failEveryCreation("camera view", [&] { renderCameraView(device(), geo, radiance, cam, 1); });
  EXPECT_GT(made, 10);
}

TEST(Owners, AreMoveOnlyAndCountTheirKind) {
  static_assert(!std::is_copy_constructible_v<vk::Buffer> && std::is_move_constructible_v<vk::Buffer>);
  static_assert(!std::is_copy_assignable_v<vk::Unique<VkPipeline>>);
  const int64_t buffers = vk::liveObjects(vk::Kind::Buffer), memory = vk::liveObjects(vk::Kind::Memory);
  {
    vk::Buffer a = vk::createBuffer(device(), 64, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::Memory::Upload);
    EXPECT_EQ(vk::liveObjects(vk::Kind::Buffer), buffers + 1);
    EXPECT_EQ(vk::liveObjects(vk::Kind::Memory), memory + 1);
    vk::Buffer b = std::move(a);
    EXPECT_EQ(a.buffer.get(), VkBuffer(VK_NULL_HANDLE));
    EXPECT_NE(b.buffer.get(), VkBuffer(VK_NULL_HANDLE));
    EXPECT_EQ(vk::liveObjects(vk::Kind::Buffer), buffers + 1);
    b = vk::createBuffer(device(), 64, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::Memory::Upload);  // frees the old
    EXPECT_EQ(vk::liveObjects(vk::Kind::Buffer), buffers + 1);
  }
  EXPECT_EQ(vk::liveObjects(vk::Kind::Buffer), buffers);
  EXPECT_EQ(vk::liveObjects(vk::Kind::Memory), memory);
}

TEST(FaultInjection, CountsSubmissionsUnderItsNewNameAndTheOldOne) {
  vk::FaultInjection f = vk::parseFaultInjection("device_lost_after_submissions=3");
  EXPECT_EQ(f.afterSubmissions, 3);
  EXPECT_EQ(f.result, VK_ERROR_DEVICE_LOST);
  f = vk::parseFaultInjection("out_of_device_memory_after_batches=0");  // the older spelling
  EXPECT_EQ(f.afterSubmissions, 0);
  EXPECT_EQ(f.result, VK_ERROR_OUT_OF_DEVICE_MEMORY);
  EXPECT_EQ(vk::parseFaultInjection("").afterSubmissions, -1);
  EXPECT_EQ(vk::parseFaultInjection(nullptr).afterSubmissions, -1);
  EXPECT_THROW(vk::parseFaultInjection("device_lost_after_submissions=x"), RuntimeError);
  EXPECT_THROW(vk::parseFaultInjection("sometimes"), RuntimeError);

  // Armed on a submission: the first N run, the next throws without running.
  vk::Submission s = vk::createSubmission(device());
  s.fault = vk::parseFaultInjection("device_lost_after_submissions=2");
  for (int i = 0; i < 2; ++i) {
    vk::begin(device(), s);
    vk::submitAndWait(device(), s);
  }
  vk::begin(device(), s);
  try {
    vk::submitAndWait(device(), s);
    ADD_FAILURE() << "submission 3 ran";
  } catch (const vk::DeviceError& e) {
    EXPECT_EQ(e.result, VK_ERROR_DEVICE_LOST);
    EXPECT_NE(std::string(e.what()).find("device lost"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.submitted, 2u);
}

TEST(BatchPlan, BatchIsTheTightestOfBudgetLayersRowsHeapAndRequest) {
  BatchLimits l;
  l.resolution = 128;  // 128 * 128 * 5 * 8 = 655360 bytes of item + depth per hemicube
  l.elements = 1000;
  l.itemBudgetBytes = 655360 * 10;
  l.maxImageArrayLayers = 2048;
  l.maxRowsForBuffers = 65535;
  EXPECT_EQ(hemicubeBatch(l), 10u);  // the item budget
  l.requested = 4;
  EXPECT_EQ(hemicubeBatch(l), 4u);   // the request
  l.requested = 0;
  l.itemBudgetBytes = uint64_t(1) << 40;
  EXPECT_EQ(hemicubeBatch(l), 32u);  // the default cap
  l.maxImageArrayLayers = 30;
  EXPECT_EQ(hemicubeBatch(l), 6u);   // 5 layers each
  l.deviceLocalHeap = 2 * 16 * 1000 * 3;
  EXPECT_EQ(hemicubeBatch(l), 3u);   // half the heap at 16 bytes per element and hemicube
  l.maxRowsForBuffers = 2;
  EXPECT_EQ(hemicubeBatch(l), 2u);
  l.itemBudgetBytes = 1;
  EXPECT_EQ(hemicubeBatch(l), 1u);   // never 0
}

TEST(BatchPlan, SubmissionsHoldWholeShootersWhenTheDeviceSumsTheirSamples) {
  EXPECT_EQ(hemicubesPerSubmission(32, 1, 0.0, 0.25), 2u);    // as the one-sample planner
  EXPECT_EQ(hemicubesPerSubmission(32, 1, 0.02, 0.25), 12u);
  EXPECT_EQ(hemicubesPerSubmission(32, 4, 0.0, 0.25), 8u);    // a probe of two shooters
  EXPECT_EQ(hemicubesPerSubmission(32, 4, 0.02, 0.25), 12u);  // 3 shooters x 4 x 20 ms = 240 ms
  EXPECT_EQ(hemicubesPerSubmission(32, 4, 0.001, 0.25), 32u);
  EXPECT_EQ(hemicubesPerSubmission(30, 4, 0.001, 0.25), 28u); // whole shooters only
  EXPECT_EQ(hemicubesPerSubmission(32, 4, 0.5, 0.25), 4u);    // one shooter cannot be split
  EXPECT_EQ(hemicubesPerSubmission(32, 3, std::nan(""), 0.25), 6u);
}

TEST(Samples, SummedOnTheDeviceTheRowsAreBitwiseTheHostsAverageOfTheSampleRows) {
  // solver.hemicube_samples S > 1: with room for a whole shooter in a batch the device sums its
  // S rows before compaction (S times fewer entries read back); with a batch smaller than S
  // the host averages the S compact rows. The two must agree bit for bit (ff_compact_samples.comp
  // rounds each sample as the one-sample compaction does), for S a power of two and not.
  Scene scene = loadScene(scenePath("cornell_box.json"), {{"solver.patch_size", 120}, {"solver.element_size", 30}});
  Geometry geo = buildGeometry(scene);
  std::vector<ShooterRequest> req;
  for (uint32_t p = 0; p < geo.patches.size(); p += 5) req.push_back({p, 77 + p});
  for (uint32_t S : {3u, 4u}) {
    std::vector<SparseRow> device(req.size()), host(req.size());
    HemicubeOptions ho;
    ho.resolution = 32;
    ho.samples = S;
    ho.batch = 4 * S;
    HemicubeSource(::device(), geo, ho).computeRows(req, device);
    ho.batch = S - 1;  // too small for a shooter: the host averages
    HemicubeSource(::device(), geo, ho).computeRows(req, host);
    for (size_t k = 0; k < req.size(); ++k) {
      ASSERT_FALSE(device[k].element.empty());
      EXPECT_EQ(device[k].element, host[k].element) << "S " << S << " row " << k;
      EXPECT_EQ(device[k].factor, host[k].factor) << "S " << S << " row " << k;
    }
  }
}
