// How many hemicubes go into a batch and into each submission: plain functions of counts and
// limits, so a CPU-only test checks them (tests/raster/stability_test.cpp).
#pragma once
#include <cstdint>

namespace rad {

// What bounds a batch (hemicubes whose item buffers and rows exist at once on the device).
struct BatchLimits {
  uint32_t resolution = 128;       // hemicube R
  uint32_t elements = 0;           // row length
  uint64_t itemBudgetBytes = 0;    // item + depth images
  uint64_t deviceLocalHeap = 0;    // largest device-local heap; 0: unknown
  uint32_t maxImageArrayLayers = 0;
  uint32_t maxRowsForBuffers = 0;  // FormFactorKernels::maxShootersFor
  uint32_t requested = 0;          // the user's batch; 0: chosen (32 at most)
};
// As many hemicubes as the item-buffer budget (8 bytes a pixel: id and depth), the layer
// limit, the row buffers' range and half the device-local heap (dense rows and their pairs
// take 16 bytes per element per hemicube) allow; at least 1.
uint32_t hemicubeBatch(const BatchLimits& limits);

// How many hemicubes the next submission may hold: about targetSeconds of device time at
// secondsPerHemicube (the measured estimate; <= 0 when nothing has been measured yet, which
// gives a small probe of `probe` hemicubes), at least 1 and at most batch.
uint32_t hemicubesPerSubmission(uint32_t batch, double secondsPerHemicube, double targetSeconds,
                                uint32_t probe = 2);

// The same in whole shooters of `samples` hemicubes each (their rows are summed on the device,
// so a shooter's hemicubes share a submission): a multiple of samples, at least samples, at
// most batch rounded down to a multiple of samples. Needs batch >= samples >= 1.
uint32_t hemicubesPerSubmission(uint32_t batch, uint32_t samples, double secondsPerHemicube, double targetSeconds);

}  // namespace rad
