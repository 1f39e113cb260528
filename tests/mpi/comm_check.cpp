// Comm over MPI (base/comm.h), run by ctest under tests/mpirun at several
// rank counts: every collective against what each rank can compute alone,
// with empty buffers, unequal sizes and a few MB, and the dispatch's point to
// point. Prints one line per failed check and exits 1; 0 when all hold.
#include <cstdio>
#include <numeric>

#include "base/comm.h"

namespace {

int failures = 0;

void expect(bool ok, const char* what, int rank) {
  if (ok) return;
  std::fprintf(stderr, "comm_check: rank %d: %s\n", rank, what);
  ++failures;
}

// Rank r's buffer for rank s: (r * 7 + s * 3) % 5 MB-ish sizes, some empty.
pmlab::Bytes payload(int from, int to) {
  const size_t n = size_t((from * 7 + to * 3) % 5) * 1000003;
  pmlab::Bytes b(n);
  for (size_t i = 0; i < n; ++i) b[i] = (unsigned char)(i * 31 + size_t(from) * 17 + size_t(to));
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    pmlab::init_world(&argc, &argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "comm_check: %s\n", e.what());
    return 1;
  }
  pmlab::Comm& w = pmlab::world();
  const int r = w.rank(), n = w.size();
  if (argc > 1) expect(n == std::atoi(argv[1]), "size() is not the rank count asked", r);

  std::vector<pmlab::Bytes> to;
  for (int s = 0; s < n; ++s) to.push_back(payload(r, s));
  const std::vector<pmlab::Bytes> in = w.all_to_all(to);
  expect(int(in.size()) == n, "all_to_all: one buffer per rank", r);
  for (int s = 0; s < n; ++s)
    expect(in[size_t(s)] == payload(s, r), "all_to_all: a buffer differs", r);

  const std::vector<int> ranks = pmlab::all_gather_value(w, r);
  std::vector<int> expected(static_cast<size_t>(n));
  std::iota(expected.begin(), expected.end(), 0);
  expect(ranks == expected, "all_gather_value: not the ranks in order", r);

  const std::vector<double> sum = pmlab::all_sum(w, std::vector<double>{0.1 * r, 1.0});
  double folded = 0;
  for (int s = 0; s < n; ++s) folded += 0.1 * s;
  expect(sum.size() == 2 && sum[0] == folded && sum[1] == n, "all_sum: not the rank-order sum", r);

  const pmlab::Bytes root_data = payload(n - 1, 0);
  expect(w.broadcast(r == n - 1 ? root_data : pmlab::Bytes{}, n - 1) == root_data,
         "broadcast: not the root's data", r);
  const std::vector<pmlab::Bytes> gathered = w.gather(payload(r, r), 0);
  if (r == 0) {
    expect(int(gathered.size()) == n, "gather: one buffer per rank on the root", r);
    for (int s = 0; s < n && s < int(gathered.size()); ++s)
      expect(gathered[size_t(s)] == payload(s, s), "gather: a buffer differs", r);
  } else {
    expect(gathered.empty(), "gather: data off the root", r);
  }

  // Every rank tells rank 0 its rank twice; rank 0 answers each.
  constexpr int kTag = 7, kReply = 8;
  if (r != 0) {
    for (int i = 0; i < 2; ++i) w.send(0, kTag, pmlab::to_bytes(std::vector<int>{r, i}));
    for (int i = 0; i < 2; ++i) {
      pmlab::Message m = w.wait(kReply);
      expect(m.source == 0 && pmlab::from_bytes<int>(m.data) == std::vector<int>{r * 10 + i},
             "wait: not rank 0's replies in order", r);
    }
  } else {
    for (int i = 0; i < 2 * (n - 1); ++i) {
      pmlab::Message m = w.wait(kTag);
      const std::vector<int> v = pmlab::from_bytes<int>(m.data);
      expect(v.size() == 2 && v[0] == m.source, "wait: a message's source", r);
      w.send(m.source, kReply, pmlab::to_bytes(std::vector<int>{m.source * 10 + v[1]}));
    }
  }
  expect(!w.poll(kTag), "poll: a message nobody sent", r);
  expect(w.bytes_sent() > 0 || n == 1, "bytes_sent: nothing counted", r);
  pmlab::finalize_world();
  return failures ? 1 : 0;
}
