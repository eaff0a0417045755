// The item buffer's rule, shared by hemicube.frag and hemicube_patch.frag: the element id where
// a polygon shows its front, "no element" where it shows its back (one-sided polygons occlude
// from behind but receive nothing there). Needs raster_layout.h.
//
// Depth ties: with reverse-Z (depth = near / distance, GREATER passes) the first-drawn of two
// coincident triangles wins (skirts are drawn first: hemicube_source.h). Back faces move 2^-16
// of their distance farther, so a front face always beats a back face in the same place (a
// wall modelled as two back-to-back polygons). depth_less keeps early depth rejection.
layout(location = 0) out uint outId;
layout(depth_less) out float gl_FragDepth;

void writeItem(uint element) {
  outId = gl_FrontFacing ? element : RAD_NO_ELEMENT;
  gl_FragDepth = gl_FrontFacing ? gl_FragCoord.z : gl_FragCoord.z * float(1.0 - RASTER_BACK_FACE_PUSH);
}
