#include "core/math/transform.h"

namespace specula {

Mat3 Mat3::rotationXYZDegrees(Vec3 deg) {
  const float toRad = kPi / 180.0f;
  const float cx = std::cos(deg.x * toRad), sx = std::sin(deg.x * toRad);
  const float cy = std::cos(deg.y * toRad), sy = std::sin(deg.y * toRad);
  const float cz = std::cos(deg.z * toRad), sz = std::sin(deg.z * toRad);
  Mat3 rx, ry, rz;
  rx.row[0] = {1, 0, 0};
  rx.row[1] = {0, cx, -sx};
  rx.row[2] = {0, sx, cx};
  ry.row[0] = {cy, 0, sy};
  ry.row[1] = {0, 1, 0};
  ry.row[2] = {-sy, 0, cy};
  rz.row[0] = {cz, -sz, 0};
  rz.row[1] = {sz, cz, 0};
  rz.row[2] = {0, 0, 1};
  return rz * (ry * rx);
}

Mat3 Mat3::operator*(const Mat3& o) const {
  const Mat3 ot = o.transposed();
  Mat3 m;
  for (int i = 0; i < 3; ++i) m.row[i] = {dot(row[i], ot.row[0]), dot(row[i], ot.row[1]), dot(row[i], ot.row[2])};
  return m;
}

Mat3 Mat3::transposed() const {
  return fromColumns(row[0], row[1], row[2]);
}

Mat3 Mat3::inverse() const {
  // Rows of the inverse's transpose are the cross products of the rows (adjugate / det).
  const float invDet = 1.0f / determinant();
  const Vec3 c0 = cross(row[1], row[2]) * invDet;
  const Vec3 c1 = cross(row[2], row[0]) * invDet;
  const Vec3 c2 = cross(row[0], row[1]) * invDet;
  return fromColumns(c0, c1, c2);
}

Affine Affine::trs(Vec3 translate, Vec3 rotateDeg, Vec3 scale) {
  Affine a;
  a.linear = Mat3::rotationXYZDegrees(rotateDeg) * Mat3::scale(scale);
  a.offset = translate;
  return a;
}

}  // namespace specula
