#version 460
#extension GL_GOOGLE_include_directive : require
// The item buffer of a face: hemicube_item.glsl's rule for the triangle's element.
#include "raster_layout.h"

layout(location = 0) flat in uint vElement;

#include "hemicube_item.glsl"

void main() { writeItem(vElement); }
