// render()'s image with its rows spread over the ranks of a distributed run
// (row y to rank y mod N, so that every rank gets rows of every part of the
// picture) and each irradiance lookup answered by its map's owner. Pass one
// shades a round of rows with a lookup that records its points and answers
// zero; the points go to their owners (the collective `resolve`) and the
// answers come back; pass two shades the pixels that made lookups again,
// answering each from the list (the others' first value is final).
// PixelRenderer calls the lookups in the same sequence whatever they
// answer, so the image is render()'s, bit for bit, at the cost of tracing
// the camera and shadow rays of lit pixels twice.
#pragma once

#include <functional>
#include <vector>

#include "base/comm.h"
#include "base/image.h"
#include "photon/render.h"

namespace pmlab {

// Collective: every rank calls it once per round with its points (maybe
// none) and gets their irradiance back in the same order.
using ResolveLookups = std::function<std::vector<Rgb>(const std::vector<SurfacePoint>&)>;

// Lookups a round records per rank at most (about 28 MB of points): the
// rows of a round are as many as fit.
constexpr size_t kLookupsPerRound = size_t(1) << 20;

// The image on `root` (an empty Image elsewhere). Every rank takes the same
// number of rounds, computed from the parameters alone.
Image render_distributed(Comm& comm, const PixelRenderer& renderer, const RenderParams& params,
                         const ResolveLookups& resolve, int root);

}  // namespace pmlab
