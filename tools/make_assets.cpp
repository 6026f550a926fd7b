// specula_make_assets: generates the texture assets of the bundled scenes.
//
//   Usage:   specula_make_assets OUTDIR
//   Example: ./build/specula_make_assets scenes/assets
//
// Writes four 256x256 8-bit RGB PNGs into OUTDIR (created if missing). All are deterministic (no
// random state: the same bytes on every run) and tile seamlessly under "wrap": "repeat".
//   bumps_normal.png   tangent-space normal map, 4x4 smooth hemispherical bumps per tile.
//   ripple_normal.png  tangent-space normal map, concentric ripples about the tile centre, fading
//                      to flat before the edges.
//   bricks.png         sRGB colour texture, running-bond bricks (8 courses x 4 bricks) in mortar.
//   grid.png           sRGB uv test texture: one colour per quadrant (u, v from the bottom left:
//                      red at u,v < 0.5, green at u > 0.5, v < 0.5, blue at u < 0.5, v > 0.5,
//                      yellow at u,v > 0.5), an 8x8 checker of light/dark cells and grid lines.
//
// Normal maps are written with raw (linear) encoding, rgb = n * 0.5 + 0.5, no sRGB curve: x along
// +u (right), y along +v (up in the image, since v = 0 is the bottom row), z out of the surface.
// Colour textures hold linear values encoded with the sRGB curve (toSrgb8).
//
// Build by hand (the CMake target is specula_make_assets, linked to specula_core):
//   g++ -std=c++17 -O2 -I. tools/make_assets.cpp core/image/tonemap.cpp core/image/png_writer.cpp -lpng16
//       -o /tmp/make_assets
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/image/png_writer.h"
#include "core/image/tonemap.h"
#include "core/math/vec.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

constexpr int kSize = 256;
constexpr double kPiD = 3.14159265358979323846;

// 8-bit RGB raster, top row first.
struct Raster8 {
  int w, h;
  std::vector<uint8_t> px;
  Raster8(int w_, int h_) : w(w_), h(h_), px(size_t(w_) * size_t(h_) * 3, 0) {}
  void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t* p = &px[(size_t(y) * size_t(w) + size_t(x)) * 3];
    p[0] = r; p[1] = g; p[2] = b;
  }
};

uint8_t unit8(double v) { return uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

// Writes with maximum zlib compression (assets are written once, read often), via a temporary
// name and a rename so that no half-written file is ever left.
void writePng(const fs::path& path, const Raster8& r, bool srgb) {
  const fs::path tmp = path.string() + ".tmp";
  std::vector<unsigned char> bytes;
  try {
    bytes = encodePngRgb8(r.px.data(), r.w, r.h, PngOptions{9, srgb});
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!f) throw std::runtime_error(path.string() + ": cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
  std::printf("%s: %dx%d, %llu bytes\n", path.string().c_str(), r.w, r.h,
              static_cast<unsigned long long>(fs::file_size(path)));
}

// Normal map from a height field given as its gradient (dh/du, dh/dv) in uv units.
Raster8 normalMap(const std::function<void(double u, double v, double* dhdu, double* dhdv)>& grad) {
  Raster8 r(kSize, kSize);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const double u = (x + 0.5) / kSize, v = 1.0 - (y + 0.5) / kSize;  // texel centres
      double gu = 0, gv = 0;
      grad(u, v, &gu, &gv);
      const double len = std::sqrt(gu * gu + gv * gv + 1.0);
      const double nx = -gu / len, ny = -gv / len, nz = 1.0 / len;
      r.set(x, y, unit8(nx * 0.5 + 0.5), unit8(ny * 0.5 + 0.5), unit8(nz * 0.5 + 0.5));
    }
  }
  return r;
}

// 4x4 bumps per tile. In a cell (coordinates c in [-0.5, 0.5]^2 in cell units) the height is
// h = R (1 - r^2/R^2)^1.5: as tall as a hemisphere of radius R, but with zero slope at the rim
// (so the normals are continuous) and at most a 56 degree tilt.
Raster8 bumps() {
  constexpr double kCells = 4, kR = 0.42;
  return normalMap([](double u, double v, double* gu, double* gv) {
    const double cu = u * kCells - std::floor(u * kCells) - 0.5;
    const double cv = v * kCells - std::floor(v * kCells) - 0.5;
    const double s = (cu * cu + cv * cv) / (kR * kR);
    if (s >= 1.0) { *gu = *gv = 0.0; return; }
    // dh/dc = -3 c sqrt(1 - s) / R (R cancels one factor); c is in cell units, scale to uv.
    const double k = -3.0 * std::sqrt(1.0 - s) / kR;
    *gu = k * cu;
    *gv = k * cv;
  });
}

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Concentric ripples about the tile centre: h = A cos(2 pi r / L) (1 - smoothstep(0.30, 0.47, r)),
// (cos: smooth at the centre) flat beyond r = 0.47, so the tile edges are flat and tiling is
// seamless. Gradient by central differences.
Raster8 ripples() {
  constexpr double kL = 0.075, kA = 0.8 * kL / (2 * kPiD);  // peak slope about 0.8 (39 degrees)
  auto height = [](double u, double v) {
    const double r = std::hypot(u - 0.5, v - 0.5);
    return kA * std::cos(2 * kPiD * r / kL) * (1.0 - smoothstep(0.30, 0.47, r));
  };
  return normalMap([&](double u, double v, double* gu, double* gv) {
    const double e = 1e-5;
    *gu = (height(u + e, v) - height(u - e, v)) / (2 * e);
    *gv = (height(u, v + e) - height(u, v - e)) / (2 * e);
  });
}

// Integer hash -> [0, 1), deterministic.
double hash01(uint32_t a, uint32_t b, uint32_t c = 0) {
  uint32_t h = a * 0x8da6b343u ^ b * 0xd8163841u ^ c * 0xcb1ab31fu;
  h ^= h >> 16; h *= 0x7feb352du; h ^= h >> 15; h *= 0x846ca68bu; h ^= h >> 16;
  return double(h) / 4294967296.0;
}

// Smooth periodic value noise over the tile (period `cells` lattice cells).
double valueNoise(double x, double y, int cells, uint32_t seed) {
  const double fx = x * cells, fy = y * cells;
  const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
  const double tx = smoothstep(0, 1, fx - ix), ty = smoothstep(0, 1, fy - iy);
  auto at = [&](int i, int j) {
    return hash01(uint32_t(((i % cells) + cells) % cells), uint32_t(((j % cells) + cells) % cells), seed);
  };
  const double a = at(ix, iy) + (at(ix + 1, iy) - at(ix, iy)) * tx;
  const double b = at(ix, iy + 1) + (at(ix + 1, iy + 1) - at(ix, iy + 1)) * tx;
  return a + (b - a) * ty;
}

uint8_t srgb8(double linear) { return toSrgb8(float(linear), 1.0f, Tonemap::Clamp); }

// Running-bond bricks: 8 courses of 32 px, 4 bricks of 64 px per course, alternate courses offset by
// half a brick, 4 px mortar joints. Per-brick tint, gentle noise, darkened brick edges.
Raster8 bricks() {
  Raster8 r(kSize, kSize);
  constexpr int kCourse = 32, kBrick = 64, kJoint = 4;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const int course = y / kCourse;
      const int xs = x + (course % 2) * (kBrick / 2);
      const int col = (xs / kBrick) % (kSize / kBrick);
      const int by = y % kCourse, bx = xs % kBrick;  // position within the brick cell
      const double u = (x + 0.5) / kSize, v = (y + 0.5) / kSize;
      const double grain = valueNoise(u, v, 64, 7) - 0.5;
      Vec3 c;
      if (by < kJoint || bx < kJoint) {
        const double m = 0.30 + 0.05 * grain;
        c = Vec3(float(m), float(m * 0.97), float(m * 0.92));
      } else {
        const double tint = 0.75 + 0.45 * hash01(uint32_t(course), uint32_t(col), 1);
        const double hue = hash01(uint32_t(course), uint32_t(col), 2) - 0.5;
        // Distance to the nearest joint, for a soft darkening at the brick edges.
        const int ex = std::min(bx - kJoint, kBrick - 1 - bx), ey = std::min(by - kJoint, kCourse - 1 - by);
        const double edge = 0.8 + 0.2 * smoothstep(0.0, 3.0, double(std::min(ex, ey)));
        const double n = 1.0 + 0.18 * grain + 0.08 * (valueNoise(u, v, 16, 9) - 0.5);
        const double k = tint * edge * n;
        c = Vec3(float(0.42 * k), float((0.13 + 0.04 * hue) * k), float((0.08 + 0.02 * hue) * k));
      }
      r.set(x, y, srgb8(c.x), srgb8(c.y), srgb8(c.z));
    }
  }
  return r;
}

// uv test grid: quadrant colours, an 8x8 checker of light and dark cells, thin lines between
// cells, thicker lines along the quadrant borders (and the tile edges, which meet when tiled).
Raster8 grid() {
  Raster8 r(kSize, kSize);
  const Vec3 quadrant[2][2] = {
      // [top][right]
      {Vec3(0.80f, 0.08f, 0.06f), Vec3(0.10f, 0.60f, 0.10f)},  // bottom: red, green
      {Vec3(0.08f, 0.18f, 0.85f), Vec3(0.85f, 0.72f, 0.05f)},  // top: blue, yellow
  };
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const int row = kSize - 1 - y;  // counted from the bottom, like v
      const bool top = row >= kSize / 2, right = x >= kSize / 2;
      Vec3 c = quadrant[top][right];
      const int cx = x / 32, cy = row / 32;
      if ((cx + cy) % 2 == 1) c = c * 0.55f;
      const int lx = x % 32, ly = row % 32;
      const bool thin = lx == 0 || ly == 0;
      const int qx = x % 128, qy = row % 128;
      const bool thick = qx <= 1 || qx >= 126 || qy <= 1 || qy >= 126;
      if (thick) c = Vec3(0.02f);
      else if (thin) c = Vec3(0.9f);
      r.set(x, y, srgb8(c.x), srgb8(c.y), srgb8(c.z));
    }
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  try {
    const fs::path dir = argv[1];
    fs::create_directories(dir);
    writePng(dir / "bumps_normal.png", bumps(), false);
    writePng(dir / "ripple_normal.png", ripples(), false);
    writePng(dir / "bricks.png", bricks(), true);
    writePng(dir / "grid.png", grid(), true);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "specula_make_assets: %s\n", e.what());
    return 1;
  }
  return 0;
}
