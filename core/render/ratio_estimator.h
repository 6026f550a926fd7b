#pragma once
// The ratio estimator of diffuse area light (render.direct_estimator "ratio"; Heitz, Hill and McGuire
// 2018, "Combining analytic direct illumination and stochastic shadows"; docs/numerics.md, "The
// ratio estimator"). A camera sample's radiance holds the plain sampled light; besides it the sample
// reports, for the lights that have a closed form (rectangles), three terms of the diffuse light:
//   shadowed    S  the sampled diffuse light with shadows (a colour: it is part of the radiance),
//   unshadowed  U  the same samples without shadows, as a scalar weight w * cos / pdf,
//   analytic    A  the closed form of what U estimates, w * Lambert's polygon integral,
// with w = the path's weight * luminance(rho / pi * L), so S = chroma * U * visibility per light
// sample. A pixel's value is (sum - sum S + sum S * sum A / sum U) / n: the shadowed light rescaled by
// how far its unshadowed samples fell from the closed form. E[A] = E[U] whatever w is, so the value
// tends to E[radiance] as n grows (consistent; the bias falls like 1/n), while unoccluded light has
// no noise at all. The sums are per pixel over all its samples: a ratio per sample or per pass would
// keep its bias however many samples are taken.
#include "core/math/vec.h"

namespace specula {

// One camera sample's terms.
struct RatioTerms {
  Color shadowed{0.0f};
  float unshadowed = 0.0f;
  float analytic = 0.0f;
};

// A pixel's sums of its samples' terms, and those of its odd-indexed samples (film.h keeps even and
// odd halves apart for the error estimate; the shadowed light's odd half as luminance only).
struct RatioSums {
  Color shadowed{0.0f};
  float unshadowed = 0.0f, analytic = 0.0f;
  float shadowedLumOdd = 0.0f, unshadowedOdd = 0.0f, analyticOdd = 0.0f;

  void add(const RatioTerms& t, bool odd) {
    shadowed += t.shadowed;
    unshadowed += t.unshadowed;
    analytic += t.analytic;
    if (!odd) return;
    shadowedLumOdd += luminance(t.shadowed);
    unshadowedOdd += t.unshadowed;
    analyticOdd += t.analytic;
  }
  RatioSums& operator+=(const RatioSums& o) {
    shadowed += o.shadowed;
    unshadowed += o.unshadowed;
    analytic += o.analytic;
    shadowedLumOdd += o.shadowedLumOdd;
    unshadowedOdd += o.unshadowedOdd;
    analyticOdd += o.analyticOdd;
    return *this;
  }
};

// What the shadowed light gains: sum S * (sum A / sum U - 1), for a colour or a luminance. Nothing
// while no unshadowed sample is known (the plain sampled value stands). Bounded: S <= chroma * U
// sample by sample, so S * A / U <= chroma * A however small U is.
template <class T>
T ratioGain(T shadowed, float analytic, float unshadowed) {
  if (!(unshadowed > 0.0f)) return shadowed * 0.0f;
  return shadowed * (analytic / unshadowed - 1.0f);
}

// The luminance sums of a pixel's even and odd halves under the ratio estimator, each half with its
// own ratio (the error estimate compares them; film.h).
struct RatioHalves {
  float even, odd;
};
inline RatioHalves ratioHalves(float lumTotal, float lumOdd, const RatioSums& r) {
  const float sOdd = r.shadowedLumOdd, sEven = luminance(r.shadowed) - sOdd;
  return {lumTotal - lumOdd + ratioGain(sEven, r.analytic - r.analyticOdd, r.unshadowed - r.unshadowedOdd),
          lumOdd + ratioGain(sOdd, r.analyticOdd, r.unshadowedOdd)};
}

}  // namespace specula
