#include "photon/distributed_trace.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "base/error.h"
#include "base/huge_pages.h"
#include "base/progress.h"
#include "base/stopwatch.h"
#include "scene/scene.h"

namespace pmlab {

namespace {

// The probe round: this many batches a rank, to learn the stored-per-path rate.
constexpr uint64_t kProbeBatches = 4;
// Rounds aim this many standard deviations of the count away from the end:
// below it while the uncertainty is large, beyond it in the last round.
constexpr double kSigmas = 3;
// Photons reserved beyond a round's, as a fraction of a rank's share of what
// is left: the later rounds' (about 1 % of it), without moving the photons.
constexpr double kReserveMargin = 0.05;
// The point-to-point tag of the stored-power sum passed from rank to rank.
constexpr int kStoredPowerTag = 1801;

// One rank's piece of a round, as all ranks learn it.
struct PieceCounts {
  uint64_t paths = 0, stored = 0;
};

PathCounts& operator+=(PathCounts& a, const PathCounts& b) {
  a.paths += b.paths, a.stored += b.stored, a.rays += b.rays;
  a.escaped += b.escaped, a.depth_capped += b.depth_capped;
  return a;
}

// The paths of the next round, from the paths and photons of the rounds so far.
uint64_t round_paths(uint64_t photons_left, uint64_t paths, uint64_t stored, int ranks,
                     uint32_t batch) {
  const double min_round = double(ranks) * batch;  // a batch a rank
  if (paths == 0) return uint64_t(min_round) * kProbeBatches;
  if (stored == 0) return std::max(uint64_t(min_round), paths);  // double the paths so far
  const double rate = double(stored) / double(paths), need = double(photons_left) / rate;
  // The relative uncertainty of the count `need` paths bring: the rate's and
  // the count's own, both about Poisson.
  const double u = std::sqrt(1 / double(stored) + 1 / double(photons_left));
  double size = need * (1 + kSigmas * u) + min_round;  // should finish
  if (need * kSigmas * u > min_round && kSigmas * u < 0.5)
    size = need * (1 - kSigmas * u);  // should fall short, by little
  return uint64_t(std::min(size, 1e15));
}

// Path a + (b - a) * r / n without overflow.
uint64_t split(uint64_t a, uint64_t b, int r, int n) {
  return a + uint64_t((unsigned __int128)(b - a) * unsigned(r) / unsigned(n));
}

// The stored power summed in path order, as trace_photons sums it: the
// running sum travels from the holder of each chunk to the next.
Rgb stored_power_in_order(Comm& comm, const TracedShare& share,
                          const std::vector<int>& chunk_holders) {
  double sum[3] = {0, 0, 0};
  size_t mine = 0;  // this rank's next chunk
  for (size_t c = 0; c < chunk_holders.size(); ++c) {
    if (chunk_holders[c] != comm.rank()) continue;
    if (c > 0 && chunk_holders[c - 1] != comm.rank()) {
      const std::vector<double> in = from_bytes<double>(comm.wait(kStoredPowerTag).data);
      std::copy(in.begin(), in.end(), sum);
    }
    const PhotonChunk& chunk = share.chunks.at(mine++);
    const Photon* begin = share.photons.data() + chunk.begin;
    add_powers(begin, begin + chunk.count, sum);
    if (c + 1 < chunk_holders.size() && chunk_holders[c + 1] != comm.rank())
      comm.send(chunk_holders[c + 1], kStoredPowerTag, to_bytes(std::vector<double>(sum, sum + 3)));
  }
  const std::vector<double> total = from_bytes<double>(
      comm.broadcast(to_bytes(std::vector<double>(sum, sum + 3)), chunk_holders.back()));
  return Rgb(float(total.at(0)), float(total.at(1)), float(total.at(2)));
}

TraceStats to_stats(const PathCounts& c) {
  TraceStats s;
  s.emitted = c.paths, s.stored = c.stored, s.rays = c.rays;
  s.escaped = c.escaped, s.depth_capped = c.depth_capped;
  return s;
}

}  // namespace

TracedShare trace_photons_distributed(Comm& comm, const Mesh& mesh, const EmbreeScene& scene,
                                      const TraceParams& params) {
  validate(params);
  Stopwatch clock;
  const PhotonPaths paths(mesh, scene, params);
  const int ranks = comm.size(), rank = comm.rank();
  TracedShare share;
  std::vector<Photon>& out = share.photons;
  PathCounts local;
  std::vector<int> chunk_holders;  // of every rank's chunks, in path order
  // Rank 0's own photons, and the others' after each round.
  std::unique_ptr<Progress> progress;
  if (rank == 0) progress = std::make_unique<Progress>("trace", params.photons, "photons");

  uint64_t done_paths = 0, done_stored = 0;  // of the rounds that fell short
  std::vector<PathCounts> batch_ends;
  for (;;) {
    const uint64_t left = params.photons - done_stored;
    const uint64_t size = round_paths(left, done_paths, done_stored, ranks, params.batch);
    const uint64_t end = done_paths + size;
    const uint64_t a = split(done_paths, end, rank, ranks),
                   b = split(done_paths, end, rank + 1, ranks);
    if (done_stored > 0) {  // room for the piece's photons at the rate so far
      const double rate = double(done_stored) / double(done_paths);
      const size_t expect =
          size_t(double(b - a) * rate * 1.02) + params.batch + size_t(params.max_depth) + 1;
      if (out.capacity() < out.size() + expect) {
        // With room for the later rounds too (a share of kReserveMargin of
        // what is left), so that the photons are not moved again for them.
        out.reserve(out.size() + expect + size_t(double(left) / ranks * kReserveMargin));
        advise_huge_pages(out.data(), out.capacity() * sizeof(Photon));
      }
    }
    const size_t begin = out.size();
    batch_ends.clear();
    const PhotonPaths::Run run =
        paths.trace(a, b, left, out, UINT64_MAX, &batch_ends, progress.get());
    const std::vector<PieceCounts> pieces =
        all_gather_value(comm, PieceCounts{run.counts.paths, run.counts.stored});

    // The first piece whose photons complete the count, and those before it.
    int stop = -1;
    uint64_t before = 0;  // photons of this round before piece `stop` (or all)
    for (int r = 0; r < ranks && stop < 0; ++r) {
      if (before + pieces[size_t(r)].stored >= left)
        stop = r;
      else
        before += pieces[size_t(r)].stored;
    }
    if (progress)
      for (int r = 1; r < ranks; ++r) progress->add(pieces[size_t(r)].stored);

    // Before the stop every piece was traced whole (a piece stops early
    // only where its own photons complete the count).
    uint64_t first = done_stored;  // global index of this piece's first photon
    for (int r = 0; r < std::min(rank, stop < 0 ? ranks : stop); ++r)
      first += pieces[size_t(r)].stored;
    PathCounts mine;
    if (stop < 0 || rank < stop) {
      mine = run.counts;
    } else if (rank == stop) {
      // Cut at the first path where this piece brings the count: find its
      // batch and trace that batch again, up to that path.
      const uint64_t want = left - before;
      size_t j = 0;
      while (batch_ends[j].stored < want) ++j;
      const PathCounts prev = j > 0 ? batch_ends[j - 1] : PathCounts{};
      out.resize(begin + prev.stored);
      mine = prev;
      mine += paths
                  .trace(a + prev.paths, a + batch_ends[j].paths, want - prev.stored, out,
                         UINT64_MAX, nullptr, nullptr)
                  .counts;
    }
    out.resize(begin + mine.stored);  // later pieces dropped
    local += mine;
    if (mine.stored > 0) share.chunks.push_back({first, begin, size_t(mine.stored)});
    // Every rank's chunks of this round, in path order.
    for (int r = 0; r <= (stop < 0 ? ranks - 1 : stop); ++r)
      if ((r == stop ? left - before : pieces[size_t(r)].stored) > 0) chunk_holders.push_back(r);

    if (stop >= 0) break;
    done_paths = end;
    done_stored += before;
    if (done_stored == 0 && done_paths >= kMaxBarrenPaths)
      throw InputError(barren_message(done_paths, params.map));
  }
  if (progress) progress->finish();

  const std::vector<uint64_t> sums =
      all_sum(comm, std::vector<uint64_t>{local.paths, local.stored, local.rays, local.escaped,
                                          local.depth_capped});
  share.stats = to_stats({sums[0], sums[1], sums[2], sums[3], sums[4]});
  share.local = to_stats(local);

  normalise_powers(out.data(), out.data() + out.size(), share.stats.emitted);
  double own[3] = {0, 0, 0};
  add_powers(out.data(), out.data() + out.size(), own);
  share.local.stored_power = Rgb(float(own[0]), float(own[1]), float(own[2]));
  share.stats.stored_power = stored_power_in_order(comm, share, chunk_holders);
  share.stats.emitted_power = share.local.emitted_power = emitted_power(mesh);
  share.stats.seconds = share.local.seconds = clock.seconds();
  return share;
}

TraceResult gather_photons(Comm& comm, TracedShare share, int root) {
  TraceResult result;
  result.stats = share.stats;
  const bool at_root = comm.rank() == root;
  if (at_root) result.photons.resize(share.stats.stored);
  auto place = [&](const PhotonChunk& chunk, const Photon* photons) {
    if (chunk.first + chunk.count > result.photons.size())
      throw std::logic_error("gather_photons: a chunk beyond the photons stored");
    std::memcpy(result.photons.data() + chunk.first, photons, chunk.count * sizeof(Photon));
  };
  if (at_root)
    for (const PhotonChunk& chunk : share.chunks) place(chunk, share.photons.data() + chunk.begin);
  // One rank at a time, so that the root holds one rank's photons besides the result.
  for (int r = 0; r < comm.size(); ++r) {
    if (r == root) continue;
    Bytes mine;
    if (comm.rank() == r) {
      // [u64 chunks][PhotonChunk...][Photon...]
      const uint64_t n = share.chunks.size();
      const size_t chunk_bytes = n * sizeof(PhotonChunk);
      mine.resize(sizeof n + chunk_bytes + share.photons.size() * sizeof(Photon));
      std::memcpy(mine.data(), &n, sizeof n);
      if (n > 0) std::memcpy(mine.data() + sizeof n, share.chunks.data(), chunk_bytes);
      if (!share.photons.empty())
        std::memcpy(mine.data() + sizeof n + chunk_bytes, share.photons.data(),
                    share.photons.size() * sizeof(Photon));
      share.photons = {};
    }
    const std::vector<Bytes> got = comm.gather(std::move(mine), root);
    if (!at_root) continue;
    const Bytes& in = got.at(size_t(r));
    uint64_t n = 0;
    std::memcpy(&n, in.data(), sizeof n);
    std::vector<PhotonChunk> chunks(n);
    if (in.size() < sizeof n + n * sizeof(PhotonChunk))
      throw std::logic_error("gather_photons: a short message");
    if (n > 0) std::memcpy(chunks.data(), in.data() + sizeof n, n * sizeof(PhotonChunk));
    const auto* photons =
        reinterpret_cast<const Photon*>(in.data() + sizeof n + n * sizeof(PhotonChunk));
    for (const PhotonChunk& chunk : chunks) place(chunk, photons + chunk.begin);
  }
  return result;
}

}  // namespace pmlab
