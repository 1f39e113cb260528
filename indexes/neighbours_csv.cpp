#include "indexes/neighbours_csv.h"

#include <algorithm>
#include <charconv>
#include <string>

namespace pmlab {

namespace {

// to_chars: locale-independent, and the shortest form that reads back the same.
template <typename T>
void append(std::string& s, T value, char separator) {
  char buf[32];
  s.append(buf, std::to_chars(buf, buf + sizeof buf, value).ptr);
  s += separator;
}

}  // namespace

void write_neighbours_csv(std::ostream& os, const std::vector<std::vector<Neighbor>>& answers) {
  os << "query,rank,id,dist2\n";
  std::vector<Neighbor> sorted;
  std::string rows;
  for (size_t q = 0; q < answers.size(); ++q) {
    sorted = answers[q];
    std::sort(sorted.begin(), sorted.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.id < b.id);
    });
    rows.clear();
    for (size_t rank = 0; rank < sorted.size(); ++rank) {
      append(rows, q, ',');
      append(rows, rank, ',');
      append(rows, sorted[rank].id, ',');
      append(rows, sorted[rank].dist2, '\n');
    }
    os.write(rows.data(), std::streamsize(rows.size()));
  }
}

}  // namespace pmlab
