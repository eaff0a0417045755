// A fixture for the floors check (never compiled): solver/ must not include Vulkan, and a
// scene/ file must not reach up into mesh/.
#include <vulkan/vulkan.h>
#include "mesh/geometry.h"
