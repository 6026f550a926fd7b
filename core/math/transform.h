#pragma once
// 3x3 matrices and affine transforms (used for mesh transforms and the ellipsoid frame).
#include "core/math/vec.h"

namespace specula {

struct Mat3 {
  Vec3 row[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  static Mat3 fromColumns(Vec3 c0, Vec3 c1, Vec3 c2) {
    Mat3 m;
    m.row[0] = {c0.x, c1.x, c2.x};
    m.row[1] = {c0.y, c1.y, c2.y};
    m.row[2] = {c0.z, c1.z, c2.z};
    return m;
  }
  static Mat3 scale(Vec3 s) {
    Mat3 m;
    m.row[0] = {s.x, 0, 0};
    m.row[1] = {0, s.y, 0};
    m.row[2] = {0, 0, s.z};
    return m;
  }
  // Rotation about x, then y, then z (angles in degrees): R = Rz * Ry * Rx.
  static Mat3 rotationXYZDegrees(Vec3 deg);
  Vec3 operator*(Vec3 v) const { return {dot(row[0], v), dot(row[1], v), dot(row[2], v)}; }
  Mat3 operator*(const Mat3& o) const;
  Mat3 transposed() const;
  float determinant() const { return dot(row[0], cross(row[1], row[2])); }
  Mat3 inverse() const;  // caller ensures determinant != 0
};

struct Affine {
  Mat3 linear;
  Vec3 offset;
  Vec3 point(Vec3 p) const { return linear * p + offset; }
  Vec3 vector(Vec3 v) const { return linear * v; }
  // Normals transform with the inverse transpose.
  Vec3 normal(Vec3 n) const { return linear.inverse().transposed() * n; }
  // translate * rotate * scale, the order a user means by {translate, rotate_deg, scale}.
  static Affine trs(Vec3 translate, Vec3 rotateDeg, Vec3 scale);
};

}  // namespace specula
