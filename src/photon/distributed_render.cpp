#include "photon/distributed_render.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>

namespace pmlab {

Image render_distributed(Comm& comm, const PixelRenderer& renderer, const RenderParams& params,
                         const ResolveLookups& resolve, int root) {
  const int ranks = comm.size(), rank = comm.rank(), width = params.width;
  const int my_rows = rank < params.height ? (params.height - rank + ranks - 1) / ranks : 0;
  const int most_rows = (params.height + ranks - 1) / ranks;  // rank 0's
  const size_t per_row =
      size_t(width) * size_t(params.samples) * size_t(std::max(1, params.final_gather));
  const int round_rows = int(std::max<size_t>(1, kLookupsPerRound / per_row));
  const int rounds = (most_rows + round_rows - 1) / round_rows;

  std::vector<Rgb> mine(size_t(my_rows) * size_t(width));
  for (int round = 0; round < rounds; ++round) {
    const int first = std::min(my_rows, round * round_rows);
    const int count = std::min(my_rows, first + round_rows) - first;
    // Pass one: each row's lookups, pixel by pixel (begin[x] .. begin[x + 1]).
    struct Row {
      std::vector<SurfacePoint> points;
      std::vector<size_t> begin;
    };
    std::vector<Row> recorded(size_t(std::max(count, 0)));
    tbb::parallel_for(0, count, [&](int j) {
      const int y = rank + (first + j) * ranks;
      Row& row = recorded[size_t(j)];
      const IrradianceLookup record = [&](const SurfacePoint& sp) {
        row.points.push_back(sp);
        return Rgb();
      };
      Rgb* out = mine.data() + size_t(first + j) * size_t(width);
      for (int x = 0; x < width; ++x) {
        row.begin.push_back(row.points.size());
        out[x] = renderer.pixel(x, y, record);  // final where it made no lookup
      }
      row.begin.push_back(row.points.size());
    });
    std::vector<SurfacePoint> points;
    std::vector<size_t> row_begin;
    for (const Row& row : recorded) {
      row_begin.push_back(points.size());
      points.insert(points.end(), row.points.begin(), row.points.end());
    }
    const std::vector<Rgb> answers = resolve(points);
    if (answers.size() != points.size())
      throw std::logic_error("render_distributed: an answer per lookup");
    // Pass two: the pixels that made lookups, shaded again with the answers.
    tbb::parallel_for(0, count, [&](int j) {
      const int y = rank + (first + j) * ranks;
      const Row& row = recorded[size_t(j)];
      Rgb* out = mine.data() + size_t(first + j) * size_t(width);
      for (int x = 0; x < width; ++x) {
        if (row.begin[size_t(x)] == row.begin[size_t(x) + 1]) continue;
        size_t next = row_begin[size_t(j)] + row.begin[size_t(x)];
        const IrradianceLookup replay = [&](const SurfacePoint&) { return answers[next++]; };
        out[x] = renderer.pixel(x, y, replay);
        if (next != row_begin[size_t(j)] + row.begin[size_t(x) + 1])
          throw std::logic_error("render_distributed: the replay asked another number of lookups");
      }
    });
  }

  std::vector<Bytes> rows = comm.gather(to_bytes(mine), root);
  if (rank != root) return {};
  Image image(width, params.height);
  for (int r = 0; r < ranks; ++r) {
    const std::vector<Rgb> got = from_bytes<Rgb>(rows[size_t(r)]);
    for (size_t j = 0; j * size_t(width) < got.size(); ++j)
      std::copy_n(got.begin() + long(j * size_t(width)), width,
                  image.pixels.begin() + long(size_t(r + int(j) * ranks) * size_t(width)));
  }
  return image;
}

}  // namespace pmlab
