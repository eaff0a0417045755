#include "formfactor/hemicube.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

namespace rad {

HemicubeFrame makeFrame(const glm::dvec3& centre, const glm::dvec3& normal, double offset, double angle) {
  HemicubeFrame f;
  f.n = glm::normalize(normal);
  // Any tangent, then rotate it about n by angle.
  glm::dvec3 a = std::abs(f.n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  glm::dvec3 t0 = glm::normalize(glm::cross(a, f.n));
  glm::dvec3 b0 = glm::cross(f.n, t0);
  f.t = std::cos(angle) * t0 + std::sin(angle) * b0;
  f.b = glm::cross(f.n, f.t);
  f.eye = centre + offset * f.n;
  return f;
}

std::array<FaceProjection, kHemicubeFaces> faceProjections(const HemicubeFrame& f, double nearPlane) {
  // Each face is a view with right X, down Y and forward F, a right-handed triple (X x Y = F),
  // so polygons counter-clockwise from their front stay counter-clockwise on screen.
  // Side faces look along +-t, +-b with the normal up (Y = -n) and keep only the upper half:
  // y_ndc = 1 - 2 (q.n)/(q.F), so clipping to [-w, w] is clipping to the horizon.
  std::array<FaceProjection, kHemicubeFaces> out{};
  const glm::dvec3 forward[kHemicubeFaces] = {f.n, f.t, f.b, -f.t, -f.b};
  for (int i = 0; i < kHemicubeFaces; ++i) {
    glm::dvec3 F = forward[i], X, Y;
    if (i == 0) {
      X = f.t;
      Y = f.b;
    } else {
      Y = -f.n;
      X = glm::cross(Y, F);
    }
    glm::dvec3 rowY = i == 0 ? Y : F + 2.0 * Y;
    out[i].eyeNear = glm::vec4(glm::vec3(f.eye), float(nearPlane));
    out[i].x = glm::vec4(glm::vec3(X), 0.0f);
    out[i].y = glm::vec4(glm::vec3(rowY), 0.0f);
    out[i].w = glm::vec4(glm::vec3(F), 0.0f);
  }
  return out;
}

double deltaFormFactorTop(int R, int col, int row) {
  double x = -1.0 + (2.0 * col + 1.0) / R;
  double y = -1.0 + (2.0 * row + 1.0) / R;
  double d = x * x + y * y + 1.0;
  return 4.0 / (double(R) * R) / (M_PI * d * d);
}

double deltaFormFactorSide(int R, int col, int row) {
  double u = -1.0 + (2.0 * col + 1.0) / R;
  double z = 1.0 - (2.0 * row + 1.0) / R;
  double d = u * u + z * z + 1.0;
  return z * 4.0 / (double(R) * R) / (M_PI * d * d);
}

std::vector<uint64_t> fixedPointWeights(int R) {
  const int half = R / 2;
  const size_t nTop = size_t(R) * R, nSide = size_t(R) * half;
  std::vector<double> w(nTop + nSide);
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < R; ++c) w[size_t(r) * R + c] = deltaFormFactorTop(R, c, r);
  for (int r = 0; r < half; ++r)
    for (int c = 0; c < R; ++c) w[nTop + size_t(r) * R + c] = deltaFormFactorSide(R, c, r);
  // The side table serves four faces: it counts four times in the total.
  double total = std::accumulate(w.begin(), w.begin() + nTop, 0.0) +
                 4.0 * std::accumulate(w.begin() + nTop, w.end(), 0.0);
  std::vector<uint64_t> q(w.size());
  std::vector<double> frac(w.size());
  uint64_t sum = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    double v = w[i] / total * kFixedPointOne;
    q[i] = uint64_t(std::floor(v));
    frac[i] = v - std::floor(v);
    sum += q[i] * (i < nTop ? 1 : 4);
  }
  // Hand out the rounding remainder to the largest fractions, so the total is exactly 2^40:
  // top pixels take one unit, side pixels four (their entry counts on four faces).
  int64_t remainder = int64_t(uint64_t(kFixedPointOne) - sum);
  std::vector<size_t> order(w.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return frac[a] > frac[b]; });
  for (size_t k = 0; k < order.size() && remainder > 0; ++k) {
    size_t i = order[k];
    int64_t units = i < nTop ? 1 : 4;
    if (units <= remainder) {
      q[i] += 1;
      remainder -= units;
    }
  }
  return q;
}

void accumulateItemBuffer(const uint32_t* items, int R, const std::vector<uint64_t>& weights,
                          std::vector<uint64_t>& denseRow) {
  for (int face = 0; face < kHemicubeFaces; ++face) {
    const uint32_t* layer = items + size_t(face) * R * R;
    int rows = face == 0 ? R : R / 2;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < R; ++c) {
        uint32_t id = layer[size_t(r) * R + c];
        if (id < denseRow.size()) denseRow[id] += weights[weightIndex(R, face, c, r)];
      }
  }
}

}  // namespace rad
