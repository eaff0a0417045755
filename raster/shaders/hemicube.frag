#version 460
#extension GL_GOOGLE_include_directive : require
// The item buffer: the element id where a polygon shows its front, "no element" where it
// shows its back (one-sided polygons occlude from behind but receive nothing there).
#include "raster_layout.h"

layout(location = 0) flat in uint vElement;
layout(location = 0) out uint outId;

void main() { outId = gl_FrontFacing ? vElement : RASTER_NO_ELEMENT; }
