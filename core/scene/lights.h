#pragma once
// The closed set of light types, listed once (LightTypes), and the one interface through which the
// integrator samples all of them (LightSample; Integrator::direct in core/shading/integrator.cpp).
//
// Each light type provides
//   using Desc = ...;                  the scene format's description (api/parse_lights.cpp fills it)
//   explicit Light(const Desc&);
//   static constexpr bool kDelta;      light from one direction only: one sample, no random numbers
//   static constexpr bool kSeenByRays; also a surface that camera and secondary rays see
//                                      (then `Rectangle shape` and `bool visible`)
//   Sampler at(Vec3 p, const LightSampleSettings&) const;   the set-up for one shading point p:
//     bool lit() const;                false: p receives nothing from this light
//     uint32_t count() const;          samples to draw at p; the estimate is their mean
//     bool sample(Vec2 u, LightSample&) const;   false: this sample carries no light
//   static constexpr bool kAnalytic;   the sampler also has
//     double unshadowedCosine(Vec3 n) const;     the integral over the light's directions of
//                                      max(0, n . w) dw, in closed form: the unshadowed diffuse
//                                      light is rho / pi * radiance * that (the control variate
//                                      of Integrator::direct; docs/numerics.md)
// The reflected light a sample contributes is brdf(wi) * radiance * (cos_s * scale * visibility),
// with cos_s the cosine at the shading normal and visibility the fraction of light that reaches
// p from `point` (or from infinity along wi).
//
// A new light type is its struct (here or in a file of its own) and one entry in LightTypes; the
// integrator and PreparedScene do not change.
#include <cmath>
#include <cstdint>
#include <tuple>
#include <variant>
#include <vector>

#include "core/geometry/rectangle.h"
#include "core/math/type_list.h"
#include "core/math/dvec.h"
#include "core/math/vec.h"
#include "core/shading/lambert_polygon.h"
#include "core/shading/rectangle_light_sampler.h"

namespace specula {

struct LightSample {
  Vec3 wi;          // unit, from the shading point towards the light
  Color radiance;   // radiance, intensity or irradiance, as `scale` makes it an estimate
  float scale;      // 1 / d^2 (point), 1 (directional), the sampler's weight (area)
  Vec3 point;       // where the shadow ray ends (finite lights)
  bool atInfinity;  // the shadow ray leaves along wi and never ends (directional)
  // Field by field: assigning a braced temporary made GCC 12 build it on the stack and copy it with
  // 16-byte loads spanning its 4- and 8-byte stores, which wait for them (perf's stalled loads,
  // docs/performance.md).
  void set(Vec3 w, Color r, float sc, Vec3 pt, bool inf) {
    wi = w;
    radiance = r;
    scale = sc;
    point = pt;
    atInfinity = inf;
  }
};

struct LightSampleSettings {
  uint32_t samples = 1;  // the scene's light_samples, for lights that are sampled
  LightSampling strategy = LightSampling::SolidAngle;
};

// What the samplers of delta lights (light from one direction only) share: always one sample.
struct DeltaLightSampler {
  bool lit() const { return true; }
  uint32_t count() const { return 1; }
};

struct PointLightDesc { Vec3 position; Color intensity{1.0f}; };  // W/sr
struct DirectionalLightDesc { Vec3 direction{0, -1, 0}; Color irradiance{1.0f}; };
struct AreaLightDesc {
  Vec3 corner, edgeU, edgeV;
  Color radiance{1.0f};
  bool twoSided = false;
  bool visible = true;
};

struct PointLight {
  using Desc = PointLightDesc;
  static constexpr bool kDelta = true;
  static constexpr bool kSeenByRays = false;
  static constexpr bool kAnalytic = false;
  Vec3 position;
  Color intensity;
  explicit PointLight(const Desc& d) : position(d.position), intensity(d.intensity) {}

  class Sampler : public DeltaLightSampler {
   public:
    Sampler(const PointLight& light, Vec3 p) : light_(light), p_(p) {}
    bool sample(Vec2, LightSample& s) const {
      const Vec3 toLight = light_.position - p_;
      const float d2 = lengthSquared(toLight);
      if (!(d2 > 0.0f)) return false;
      s.set(toLight / std::sqrt(d2), light_.intensity, 1.0f / d2, light_.position, false);
      return true;
    }

   private:
    const PointLight& light_;
    Vec3 p_;
  };
  Sampler at(Vec3 p, const LightSampleSettings&) const { return {*this, p}; }
};

struct DirectionalLight {
  using Desc = DirectionalLightDesc;
  static constexpr bool kDelta = true;
  static constexpr bool kSeenByRays = false;
  static constexpr bool kAnalytic = false;
  Vec3 towardLight;  // unit vector against the direction of travel
  Color irradiance;
  explicit DirectionalLight(const Desc& d) : towardLight(-normalize(d.direction)), irradiance(d.irradiance) {}

  class Sampler : public DeltaLightSampler {
   public:
    explicit Sampler(const DirectionalLight& light) : light_(light) {}
    bool sample(Vec2, LightSample& s) const {
      s.set(light_.towardLight, light_.irradiance, 1.0f, Vec3(0.0f), true);
      return true;
    }

   private:
    const DirectionalLight& light_;
  };
  Sampler at(Vec3, const LightSampleSettings&) const { return Sampler(*this); }
};

struct AreaLight {
  using Desc = AreaLightDesc;
  static constexpr bool kDelta = false;
  static constexpr bool kSeenByRays = true;
  static constexpr bool kAnalytic = true;
  Rectangle shape;
  Color radiance;
  bool twoSided;
  bool visible;
  explicit AreaLight(const Desc& d)
      : shape(d.corner, d.edgeU, d.edgeV), radiance(d.radiance), twoSided(d.twoSided), visible(d.visible) {}
  // What a ray travelling along `dir` sees when it meets the light.
  Color emitted(Vec3 dir) const {
    const bool front = dot(dir, shape.normal()) < 0.0f;
    return (front || twoSided) ? radiance : Color(0.0f);
  }

  class Sampler {
   public:
    Sampler(const AreaLight& light, Vec3 p, const LightSampleSettings& how)
        : light_(light), p_(p), count_(how.samples), rect_(light.shape, light.twoSided, p, how.strategy) {}
    bool lit() const { return rect_.lit(); }
    uint32_t count() const { return count_; }
    bool sample(Vec2 u, LightSample& s) const {
      Vec3 y, wi;
      float w;
      if (!rect_.sample(u, y, wi, w)) return false;
      s.set(wi, light_.radiance, w, y, false);
      return true;
    }
    // Lambert's formula over the parallelogram (clipped to n's hemisphere), in double.
    double unshadowedCosine(Vec3 n) const {
      const Rectangle& r = light_.shape;
      const DVec3 c(r.corner()), u(r.edgeU()), v(r.edgeV());
      const DVec3 corners[4] = {c, c + u, c + u + v, c + v};
      return clippedCosineIntegral(corners, 4, DVec3(p_), DVec3(n));
    }

   private:
    const AreaLight& light_;
    Vec3 p_;
    uint32_t count_;
    RectangleLightSampler rect_;
  };
  Sampler at(Vec3 p, const LightSampleSettings& how) const { return {*this, p, how}; }
};

using LightTypes = TypeList<PointLight, DirectionalLight, AreaLight>;

namespace detail {
template <class... Lights>
using LightDescVariant = std::variant<typename Lights::Desc...>;
template <class... Lights>
using LightVectors = std::tuple<std::vector<Lights>...>;
}  // namespace detail

// A light in a SceneDesc: the Desc of one entry of LightTypes.
using LightDesc = LightTypes::apply<detail::LightDescVariant>;

// The lights of a prepared scene, grouped by type in the order of LightTypes.
class LightSet {
 public:
  template <class Light>
  std::vector<Light>& of() { return std::get<std::vector<Light>>(lights_); }
  template <class Light>
  const std::vector<Light>& of() const { return std::get<std::vector<Light>>(lights_); }
  // f(lights) for the vector of each type, in the order of LightTypes.
  template <class F>
  void forEachType(F&& f) const {
    std::apply([&f](const auto&... lights) { (f(lights), ...); }, lights_);
  }

 private:
  LightTypes::apply<detail::LightVectors> lights_;
};

}  // namespace specula
