#pragma once
// How a frame is split into pieces that can be rendered apart (on other machines) and merged
// (film_region.h): tile-aligned rectangles of about `piecePixels` pixels that cover the frame
// exactly once, in row-major order. A piece is a block of whole tiles: whole rows of tiles when
// a row of tiles is smaller than a piece, else a run of tiles within one row of tiles. A frame of
// at most `piecePixels` pixels is one piece.
#include <cstdint>
#include <vector>

#include "core/render/film.h"

namespace specula {

// tileSize and width, height > 0; piecePixels <= 0 means one piece.
std::vector<TileRect> planPieces(int width, int height, int tileSize, int64_t piecePixels);

}  // namespace specula
