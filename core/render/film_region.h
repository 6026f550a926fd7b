#pragma once
// The film data of one tile-aligned rectangle of a frame: per pixel the sum of its samples'
// radiance, the luminance sum of its odd-indexed samples and its sample count, through every pass
// (film.h). It is what a piece of a frame rendered elsewhere hands back (the cluster's pieces):
// regions copied into one film give that film bit for bit, so the merged image equals the image
// of a render of the whole frame on one machine.
//
// The byte form (encodeFilmRegion) is little-endian and self-describing: "SPFR", the format, the
// rectangle, then per pixel r, g, b, odd-luminance (IEEE single) and the count (uint32); format 1
// ends there, format 2 (a film of the ratio estimator) adds the pixel's RatioSums: shadowed r, g, b,
// unshadowed, analytic, and the odd halves of the three (IEEE single each).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/math/vec.h"
#include "core/render/film.h"

namespace specula {

struct FilmRegion {
  TileRect rect{0, 0, 0, 0};
  // Row-major within rect, rect.area() entries each.
  std::vector<Color> sums;
  std::vector<float> lumOdd;
  std::vector<uint32_t> counts;
  std::vector<RatioSums> ratio;  // empty, or one per pixel (the ratio estimator's sums)
};

// The region `rect` of `film` (any rectangle inside the image), and a region written into a film
// of the same frame over what was there; both throw std::invalid_argument for a rectangle that
// leaves the image.
FilmRegion extractRegion(const Film& film, const TileRect& rect);
void storeRegion(Film& film, const FilmRegion& region);

std::vector<unsigned char> encodeFilmRegion(const FilmRegion& region);
// Throws std::invalid_argument naming what is wrong: not a film region, another format, a
// rectangle that is empty or implausible, or a length that does not match the rectangle.
FilmRegion decodeFilmRegion(const unsigned char* data, size_t size);

}  // namespace specula
