#include "core/render/piece_plan.h"

#include <algorithm>
#include <stdexcept>

namespace specula {

std::vector<TileRect> planPieces(int width, int height, int tileSize, int64_t piecePixels) {
  if (width <= 0 || height <= 0 || tileSize <= 0) throw std::invalid_argument("planPieces: empty frame or tile");
  if (piecePixels <= 0 || int64_t(width) * height <= piecePixels) return {{0, 0, width, height}};
  const int64_t tilesX = (width + tileSize - 1) / tileSize, tilesY = (height + tileSize - 1) / tileSize;
  const int64_t tilesPerPiece = std::max<int64_t>(1, piecePixels / (int64_t(tileSize) * tileSize));
  // Whole rows of tiles when a row fits in a piece; else runs of tiles within a row.
  const int64_t across = std::min(tilesX, tilesPerPiece);
  const int64_t down = across == tilesX ? std::max<int64_t>(1, tilesPerPiece / tilesX) : 1;
  std::vector<TileRect> pieces;
  for (int64_t ty = 0; ty < tilesY; ty += down)
    for (int64_t tx = 0; tx < tilesX; tx += across)
      pieces.push_back({int(tx * tileSize), int(ty * tileSize), int(std::min<int64_t>((tx + across) * tileSize, width)),
                        int(std::min<int64_t>((ty + down) * tileSize, height))});
  return pieces;
}

}  // namespace specula
