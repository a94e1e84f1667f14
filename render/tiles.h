// Tiles: the image cut into squares, the unit of parallel work and of progress.
#pragma once

#include <algorithm>
#include <vector>

namespace camsim {

/// \brief Pixels [x0, x1) × [y0, y1) of the image.
struct Tile {
  int x0, y0, x1, y1;
  int width() const { return x1 - x0; }
  int pixels() const { return (x1 - x0) * (y1 - y0); }
};

/// Row-major tiles of side `size` (the last ones cut by the image border).
inline std::vector<Tile> makeTiles(int width, int height, int size) {
  std::vector<Tile> tiles;
  for (int y = 0; y < height; y += size)
    for (int x = 0; x < width; x += size) tiles.push_back({x, y, std::min(x + size, width), std::min(y + size, height)});
  return tiles;
}

}  // namespace camsim
