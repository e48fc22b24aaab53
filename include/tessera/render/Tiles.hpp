#pragma once

#include <omp.h>

#include <algorithm>
#include <utility>

namespace tessera {

// The pixel rectangle [x0, x1) x [y0, y1) of one tile.
struct Tile {
    int x0, y0, x1, y1;
};

// An image cut into square tiles of `size` pixels, in rows from the top left; edge tiles are cut
// short.
struct TileGrid {
    int width;
    int height;
    int size;
    int tilesX;
    int tilesY;

    TileGrid(int imageWidth, int imageHeight, int tileSize)
        : width(imageWidth),
          height(imageHeight),
          size(tileSize),
          tilesX((imageWidth + tileSize - 1) / tileSize),
          tilesY((imageHeight + tileSize - 1) / tileSize) {}

    int count() const { return tilesX * tilesY; }
    Tile tile(int index) const {
        const int x0 = (index % tilesX) * size;
        const int y0 = (index / tilesX) * size;
        return {x0, y0, std::min(x0 + size, width), std::min(y0 + size, height)};
    }
};

// Runs renderTile(tile) for tiles [first, first + count) of the grid on `threads` OpenMP threads
// (0: OpenMP's default), handing the tiles out one at a time as threads come free (the report's
// schedule(dynamic, 1)).
template <class RenderTile>
void forEachTile(const TileGrid& grid, int first, int count, int threads, RenderTile&& renderTile) {
    const int end = first + count;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads > 0 ? threads : omp_get_max_threads())
    for (int index = first; index < end; ++index) {
        renderTile(grid.tile(index));
    }
}

// The same for every tile of the grid.
template <class RenderTile>
void forEachTile(const TileGrid& grid, int threads, RenderTile&& renderTile) {
    forEachTile(grid, 0, grid.count(), threads, std::forward<RenderTile>(renderTile));
}

}  // namespace tessera
